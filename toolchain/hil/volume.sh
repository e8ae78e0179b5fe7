#!/usr/bin/env bash
# Faults at volume on a real vcan (issue 29), for docs/report/hil.md; too long for make test:
#   the silence case with 40 lockstep runs (at least 1,000 silences while monitoring) and 200
#   kills of the simulator (tests/hil/silence.sh), then the soak: erm-ecu in real time for
#   12,000 ticks beside episode after episode with random faults (tests/hil/soak.sh).
# Each one's output and kept files in BUILD/hil-volume/{silence,soak}/; a summary of both in
# BUILD/hil-volume/summary.txt. Exit status: 0 when both pass. About 90 minutes here (TCG).
# usage: toolchain/hil/volume.sh [BUILD_DIR]   (default build/release; make hil-volume)
set -uo pipefail
build=${1:-build/release}
cd "$(dirname "$0")/../.."
out="$build/hil-volume"
rm -rf "$out"
mkdir -p "$out"
status=0
run() {  # run NAME SCRIPT ARGS...: one case, its output kept and summarised
  local name=$1 script=$2 start=$SECONDS
  shift 2
  echo "hil-volume: $name ..." >&2
  ERM_HIL_KEEP="$out/$name" "tests/hil/$script" "$build/bin" . "$@" >"$out/$name.log" 2>&1 || status=1
  {
    echo "## $name ($((SECONDS - start)) s): $(tail -n 1 "$out/$name.log")"
    grep -E '^(lockstep|killed|soak)\b|^FAIL' "$out/$name.log"
  } | tee -a "$out/summary.txt"
}
echo "# hil-volume at $(git rev-parse --short HEAD), $(date -u +%Y-%m-%d), $(nproc) cores" >"$out/summary.txt"
run silence silence.sh 40 200 1000
run soak soak.sh 12000 1
exit "$status"
