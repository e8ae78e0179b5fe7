#!/usr/bin/env bash
# Builds the .ermq loader's libFuzzer target (clang++, ASan + UBSan) and fuzzes it for a while,
# from the committed seeds (corpus_model_blob/) plus what earlier runs in OUT_DIR found. Fails
# on any crash, sanitizer report, leak or timeout, and when clang is missing: the test must not
# pass without having fuzzed.
#   usage: run_fuzz.sh REPO_ROOT OUT_DIR [SECONDS]
set -euo pipefail

repo=$1
out=$2
seconds=${3:-30}

cxx=""
for c in clang++ clang++-14; do
  if command -v "$c" >/dev/null 2>&1; then cxx=$c; break; fi
done
if [ -z "$cxx" ]; then
  echo "run_fuzz: clang++ not found; libFuzzer needs clang: run toolchain/install-deps.sh test (clang, libclang-rt-dev)" >&2
  exit 1
fi

mkdir -p "$out/corpus"
bin=$out/fuzz_model_blob
sanitize=(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
warn=(-Wall -Wextra -Wpedantic -Wconversion -Wshadow)

# Rebuild when any source or header it uses is newer than the binary.
if [ ! -x "$bin" ] || [ -n "$(find "$repo/tests/fuzz" "$repo/algorithms/int8" "$repo/algorithms/vae/vae_architecture.hpp" \
     "$repo/hal/base" -newer "$bin" \( -name '*.cpp' -o -name '*.hpp' \) -print -quit)" ]; then
  echo "run_fuzz: building $bin with $cxx"
  # The CRC is the hot loop over 4.3 MB per run: optimised, still under ASan, but without
  # coverage instrumentation (it has no branches worth exploring).
  "$cxx" -std=c++20 -g -O2 "${sanitize[@]}" "${warn[@]}" -I"$repo" -c "$repo/hal/base/crc32.cpp" -o "$out/crc32.o"
  "$cxx" -std=c++20 -g -O1 -fsanitize=fuzzer "${sanitize[@]}" "${warn[@]}" -I"$repo" \
    "$repo/tests/fuzz/fuzz_model_blob.cpp" "$repo/algorithms/int8/model_blob.cpp" "$out/crc32.o" -o "$bin.tmp"
  mv "$bin.tmp" "$bin"
fi

# New inputs go to the first directory (the build's), never into the committed seeds.
log=$out/fuzz.log
set +e
"$bin" -max_total_time="$seconds" -max_len=4096 -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$out/" \
  "$out/corpus" "$repo/tests/fuzz/corpus_model_blob" >"$log" 2>&1
status=$?
set -e
if [ $status -ne 0 ]; then
  tail -n 60 "$log" >&2
  echo "run_fuzz: fuzz_model_blob failed (exit $status); full log: $log; crash input: $out/crash-*" >&2
  exit 1
fi
grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$log" || true
echo "run_fuzz: fuzz_model_blob ran ${seconds} s without a finding; corpus $(ls "$out/corpus" | wc -l) inputs"
