#!/usr/bin/env bash
# Builds every libFuzzer target of tests/fuzz (clang++, ASan + UBSan, -fno-sanitize-recover=all)
# and fuzzes each in turn, one at a time, from its committed seeds (tests/fuzz/corpus_NAME/)
# plus a working corpus OUT_DIR/NAME/corpus that keeps what earlier runs found (new inputs go
# there, never into the committed seeds). Fails on any crash, sanitizer report, leak, timeout or
# out-of-memory, naming the target and the input that did it (OUT_DIR/NAME/crash-*, ...), and
# when clang is missing: the test must not pass without having fuzzed.
#
#   usage: run_all.sh REPO_ROOT OUT_DIR SECONDS_PER_TARGET [TARGET...]
#          run_all.sh REPO_ROOT OUT_DIR --runs N [TARGET...]             (libFuzzer -runs=N)
#          run_all.sh REPO_ROOT OUT_DIR SECONDS --runs N [TARGET...]     (whichever comes first)
#          run_all.sh REPO_ROOT OUT_DIR --build-only [TARGET...]
# TARGETs are names from the table below (default: all). Per target it prints one line:
# name, executions, exec/s, coverage (cov: edges, ft: features), corpus size, new units, peak RSS.
#
# Building: every project source a target uses is compiled once into OUT_DIR/obj (with coverage
# instrumentation, -O1) and kept in one archive, OUT_DIR/liberm_fuzz.a, from which each target
# links what it needs. An object is rebuilt only when its source or a header it includes (its
# -MMD dependency file) is newer, or the flags changed; a target is relinked only when its own
# object or the archive is newer. Compiles run one at a time under nice.
set -euo pipefail

usage() {
  echo "usage: run_all.sh REPO_ROOT OUT_DIR {SECONDS | --runs N | SECONDS --runs N | --build-only} [TARGET...]" >&2
  exit 2
}
[ $# -ge 3 ] || usage
repo=$(cd "$1" && pwd)
mkdir -p "$2"
out=$(cd "$2" && pwd)
shift 2
seconds=""
runs=""
build_only=0
while [ $# -gt 0 ]; do
  case $1 in
    --runs) [ $# -ge 2 ] || usage; runs=$2; shift 2 ;;
    --build-only) build_only=1; shift ;;
    [0-9]*) [ -z "$seconds" ] || break; seconds=$1; shift ;;
    *) break ;;
  esac
done
[ -n "$seconds$runs" ] || [ $build_only -eq 1 ] || usage
case "${seconds}${runs}" in *[!0-9]*) usage ;; esac

# ---- The targets: name, -max_len, the project sources it uses (for the archive) -----------------
# Each target's fuzzer is tests/fuzz/fuzz_NAME.cpp, its seeds tests/fuzz/corpus_NAME/.
targets=(
  "model_blob      4096  algorithms/int8/model_blob.cpp hal/base/crc32.cpp"
  "can_codec       512   runtime/codec/messages.cpp runtime/codec/crc8.cpp runtime/codec/alive_counter.cpp hal/types/action.cpp hal/types/can_frame.cpp hal/base/status.cpp"
  "ecu_config      4096  runtime/ecu/ecu_config.cpp runtime/executive/supervisor_config.cpp runtime/executive/detector_arming.cpp
                         algorithms/bo/error_rate.cpp algorithms/bo/schedules.cpp algorithms/bo/acquisition.cpp
                         algorithms/bo/acquisition_maximiser.cpp algorithms/bo/gp_ucb_responder.cpp algorithms/bo/baseline_responders.cpp
                         algorithms/bo/responder_registry.cpp algorithms/gp/gaussian_process.cpp algorithms/gp/kernels.cpp
                         algorithms/detection/reconstruction_error.cpp algorithms/detection/quadratic_fit.cpp
                         algorithms/detection/emergency_detector.cpp algorithms/detection/corridor.cpp algorithms/detection/nominal_baseline.cpp
                         drivers/file/input_file.cpp hal/base/message_text.cpp hal/base/status.cpp hal/types/action.cpp hal/types/can_frame.cpp"
  "json            8192  runtime/host/cli/json_value.cpp runtime/host/cli/json_writer.cpp runtime/host/cli/input_file.cpp
                         drivers/file/input_file.cpp hal/base/message_text.cpp"
  "thresholds      8192  sim/experiment/thresholds.cpp runtime/host/cli/json_value.cpp runtime/host/cli/json_writer.cpp
                         runtime/host/cli/input_file.cpp runtime/executive/supervisor_config.cpp runtime/executive/detector_arming.cpp drivers/file/input_file.cpp hal/base/message_text.cpp"
  "safetensors     8192  runtime/host/model_io/safetensors_read.cpp runtime/host/model_io/safetensors_write.cpp runtime/host/model_io/dtype.cpp
                         runtime/host/cli/atomic_output.cpp runtime/host/cli/json_value.cpp runtime/host/cli/json_writer.cpp
                         runtime/host/cli/input_file.cpp drivers/file/input_file.cpp hal/base/message_text.cpp"
  "scenario        8192  sim/scenario/scenario_loader.cpp sim/scenario/scenario_draw.cpp runtime/host/cli/json_value.cpp
                         runtime/host/cli/json_writer.cpp runtime/host/cli/input_file.cpp drivers/file/input_file.cpp hal/base/message_text.cpp"
  "number_file     4096  runtime/host/cli/number_file.cpp runtime/host/cli/args.cpp runtime/host/cli/input_file.cpp
                         drivers/file/input_file.cpp hal/base/message_text.cpp"
  "socketcan       512   drivers/socketcan/socketcan_frames.cpp hal/types/can_frame.cpp"
  "shm_camera      65536 drivers/camera/shm_frame_channel.cpp drivers/camera/bus_error_guard.cpp hal/base/crc32.cpp hal/base/message_text.cpp"
  "png             16384 runtime/host/cli/png_io.cpp runtime/host/cli/atomic_output.cpp runtime/host/cli/input_file.cpp
                         drivers/file/input_file.cpp hal/base/message_text.cpp"
  "dataset         65536 sim/dataset/dataset_file.cpp runtime/host/cli/atomic_output.cpp runtime/host/cli/input_file.cpp
                         drivers/file/input_file.cpp hal/base/crc32.cpp hal/base/message_text.cpp"
)

cxx=""
for c in clang++ clang++-14; do
  if command -v "$c" >/dev/null 2>&1; then cxx=$c; break; fi
done
if [ -z "$cxx" ]; then
  echo "run_all: clang++ not found; libFuzzer needs clang: run toolchain/install-deps.sh test (clang, libclang-rt-dev)" >&2
  exit 1
fi

# The targets asked for (all by default), and the union of their sources.
declare -A max_len=()
names=()
all_names=()
for row in "${targets[@]}"; do
  read -r name len _ <<<"$row"
  all_names+=("$name")
  max_len[$name]=$len
done
if [ $# -gt 0 ]; then
  for want in "$@"; do
    [ -n "${max_len[$want]:-}" ] || { echo "run_all: no target '$want' (targets: ${all_names[*]})" >&2; exit 2; }
    names+=("$want")
  done
else
  names=("${all_names[@]}")
fi
declare -A wanted_source=()
for row in "${targets[@]}"; do
  read -r name _ srcs <<<"$(echo $row)"
  for n in "${names[@]}"; do
    if [ "$n" = "$name" ]; then
      for s in $srcs; do wanted_source[$s]=1; done
    fi
  done
done

sanitize=(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
warn=(-Wall -Wextra -Wpedantic -Wconversion -Wshadow)
common=(-std=c++20 -g "${sanitize[@]}" "${warn[@]}" -I"$repo")
instrumented=(-O1 -fsanitize=fuzzer-no-link)
# The CRC-32 is the hot loop over 4.3 MB per .ermq run and 12 KB per camera slot or dataset
# record: optimised, still under ASan, without coverage instrumentation (no branches worth
# exploring), as the .ermq target was always built.
plain_o2=(-O2)

mkdir -p "$out/obj/src" "$out/obj/fuzz"
# Objects built with other flags are rebuilt.
flags_id="$cxx ${common[*]} | ${instrumented[*]} | ${plain_o2[*]}"
if [ "$(cat "$out/obj/flags" 2>/dev/null || true)" != "$flags_id" ]; then
  rm -f "$out"/obj/src/*.[od] "$out"/obj/fuzz/*.[od] "$out/liberm_fuzz.a"
  printf '%s\n' "$flags_id" >"$out/obj/flags"
fi

# True when `obj` is missing or older than anything its dependency file lists.
stale() {
  local obj=$1 dep=${1%.o}.d f
  [ -f "$obj" ] && [ -f "$dep" ] || return 0
  for f in $(sed -e 's/^[^:]*://' -e 's/\\$//' "$dep"); do
    [ -e "$f" ] || return 0
    [ "$f" -nt "$obj" ] && return 0
  done
  return 1
}

compile() {  # source-relative-to-repo object flags...
  local src=$1 obj=$2
  shift 2
  echo "run_all: compiling $src"
  nice -n 19 "$cxx" "${common[@]}" "$@" -MMD -MP -MF "${obj%.o}.d" -c "$repo/$src" -o "$obj.tmp"
  mv "$obj.tmp" "$obj"
}

build_start=$(date +%s)
objects=()
archive_stale=0
for src in $(printf '%s\n' "${!wanted_source[@]}" | sort); do
  obj=$out/obj/src/$(echo "${src%.cpp}" | tr / _).o
  if stale "$obj"; then
    if [ "$src" = hal/base/crc32.cpp ]; then compile "$src" "$obj" "${plain_o2[@]}"; else compile "$src" "$obj" "${instrumented[@]}"; fi
  fi
  objects+=("$obj")
  [ -f "$out/liberm_fuzz.a" ] && [ ! "$obj" -nt "$out/liberm_fuzz.a" ] || archive_stale=1
done
# Only the sources of the targets asked for are compiled: the archive holds what exists
# (objects from earlier runs of other targets stay in it).
if [ $archive_stale -eq 1 ]; then
  echo "run_all: archiving $out/liberm_fuzz.a"
  rm -f "$out/liberm_fuzz.a"
  ar rcs "$out/liberm_fuzz.a" "$out"/obj/src/*.o
fi
for name in "${names[@]}"; do
  obj=$out/obj/fuzz/fuzz_$name.o
  if stale "$obj"; then compile "tests/fuzz/fuzz_$name.cpp" "$obj" -O1 -fsanitize=fuzzer; fi
  bin=$out/fuzz_$name
  if [ ! -x "$bin" ] || [ "$obj" -nt "$bin" ] || [ "$out/liberm_fuzz.a" -nt "$bin" ]; then
    echo "run_all: linking $bin"
    nice -n 19 "$cxx" -fsanitize=fuzzer "${sanitize[@]}" "$obj" "$out/liberm_fuzz.a" -lpng -lz -o "$bin.tmp"
    mv "$bin.tmp" "$bin"
  fi
done
echo "run_all: build up to date ($(($(date +%s) - build_start)) s)"
[ $build_only -eq 0 ] || exit 0

# ---- Fuzzing, one target at a time --------------------------------------------------------------
limits=()
[ -z "$seconds" ] || limits+=(-max_total_time="$seconds")
[ -z "$runs" ] || limits+=(-runs="$runs")
printf '%-12s %12s %9s %7s %8s %7s %6s %7s\n' target execs exec/s cov ft corpus new rss_mb
failed=()
for name in "${names[@]}"; do
  dir=$out/$name
  mkdir -p "$dir/corpus"
  seeds=$repo/tests/fuzz/corpus_$name
  [ -d "$seeds" ] || { echo "run_all: $name: no seed corpus $seeds" >&2; exit 1; }
  log=$dir/fuzz.log
  set +e
  (cd "$dir" && "$out/fuzz_$name" "${limits[@]}" -max_len="${max_len[$name]}" -timeout=20 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$dir/" "$dir/corpus" "$seeds") >"$log" 2>&1
  status=$?
  set -e
  final_stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -n 1; }
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  field() { echo "$last" | sed -n "s/.* $1: \([0-9]*\).*/\1/p"; }
  corp=$(echo "$last" | sed -n 's/.* corp: \([0-9]*\)\/.*/\1/p')
  printf '%-12s %12s %9s %7s %8s %7s %6s %7s\n' "$name" "$(final_stat number_of_executed_units)" "$(final_stat average_exec_per_sec)" \
    "$(field cov)" "$(field ft)" "${corp:-?}" "$(final_stat new_units_added)" "$(final_stat peak_rss_mb)"
  if [ $status -ne 0 ]; then
    tail -n 40 "$log" >&2
    artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
    echo "run_all: $name FAILED (exit $status); input: ${artifact:-none written}; log: $log" >&2
    failed+=("$name")
  fi
done
if [ ${#failed[@]} -ne 0 ]; then
  echo "run_all: findings in: ${failed[*]}" >&2
  exit 1
fi
echo "run_all: ${#names[@]} targets ran without a finding"
