#!/usr/bin/env bash
# make ecu: the aarch64 erm-ecu with its manifest and footprint report, in build/ecu/.
#   1. the cross tree (preset aarch64: toolchain/aarch64-linux-gnu.cmake) -- erm-ecu, its tests
#      and the tools they use (erm_firmware_suite);
#   2. erm-ecu's start-up on the ECU's CPU (qemu-aarch64 -cpu cortex-a53 erm-ecu --check --json);
#   3. the tick's instructions, exact (erm-bench tick --marks under qemu with the instruction-
#      count plugin, tests/bench/qemu_insn_plugin.cpp), on an A53 and on a dot-product CPU;
#   4. the tick's stack: painted (erm-bench tick --stack-paint) and by the compiler's call graph
#      (toolchain/ecu/stack_report.py);
#   5. build/ecu/{erm-ecu, manifest.json, footprint.json, report.md} (toolchain/ecu/ecu_report.py).
# usage: make-ecu.sh [--responses N]   (N responses measured per CPU; default 20)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
cd "$repo"
responses=20
case "${1:-}" in
  --responses) responses=${2:?--responses N} ;;
  --help|-h) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  "") ;;
  *) echo "make-ecu: unknown option $1 (--help)" >&2; exit 2 ;;
esac
build=build/aarch64
out=build/ecu
jobs=${JOBS:-2}

toolchain/install-deps.sh build aarch64
cmake --preset aarch64 ${CMAKE_FLAGS:--DERM_WERROR=ON} >/dev/null
cmake --build --preset aarch64 -j "$jobs"

mkdir -p "$out"
aarch64-linux-gnu-strip -o "$out/erm-ecu" "$build/bin/erm-ecu"
root_libs="$repo/build/aarch64-root/usr/lib/aarch64-linux-gnu:$repo/build/aarch64-root/lib/aarch64-linux-gnu"
qemu() {  # qemu CPU PROGRAM ARGS...: as CTest runs the aarch64 tests
  local cpu=$1
  shift
  qemu-aarch64 -cpu "$cpu" -L /usr/aarch64-linux-gnu -E LD_LIBRARY_PATH="$root_libs" "$@"
}

step() { printf 'make-ecu: %s\n' "$*" >&2; }
step "[1/4] start-up of the artefact on a Cortex-A53 (erm-ecu --check)"
ule=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["locations"]["A"]["ule"])' runtime/models/vae.thresholds.json)
qemu cortex-a53 "$out/erm-ecu" --config runtime/ecu/erm-ecu.conf --set "detector.ule=$ule" --check --json >"$out/check.json"

step "[2/4] instructions per tick ($responses responses per CPU, qemu plugin)"
g++ -std=c++20 -O2 -shared -fPIC -Wall -Wextra -I"$repo" -o "$out/qemu_insn_plugin.so" tests/bench/qemu_insn_plugin.cpp
for cpu in cortex-a53 max; do
  qemu "$cpu" -plugin "$out/qemu_insn_plugin.so,out=$out/tick_instructions_$cpu.txt" \
    "$build/bin/erm-bench" tick --marks --responses "$responses" --json >"$out/bench_$cpu.json" 2>"$out/bench_$cpu.log"
done

step "[3/4] stack of the tick: painted, and along the call graph"
qemu cortex-a53 "$build/bin/erm-bench" tick --stack-paint --responses 3 --json >"$out/stack_paint.json"
toolchain/ecu/stack_report.py "$build" --json >"$out/stack_callgraph.json"

step "[4/4] manifest and report"
toolchain/ecu/ecu_report.py --repo "$repo" --build "$build" --out "$out"
echo "make-ecu: $out/erm-ecu, $out/manifest.json, $out/footprint.json, $out/report.md"
