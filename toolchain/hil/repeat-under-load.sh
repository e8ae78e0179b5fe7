#!/usr/bin/env bash
# Runs every hil test (CTest label hil, build/release) N times in a row with two busy loops
# beside them (the machine loaded as CI's shared hosts are), and counts passes per test: a test
# that fails once in N is a failing test. Writes BUILD/hil-repeat/round_K.log and a summary
# (summary.txt, one line per test: name passes/N) that docs/report/hil.md quotes.
# usage: toolchain/hil/repeat-under-load.sh [N]      (default 10; about 10 min a round here)
set -euo pipefail
rounds=${1:-10}
cd "$(dirname "$0")/../.."
out=build/release/hil-repeat
mkdir -p "$out"
loops=()
stop_loops() { for p in "${loops[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap stop_loops EXIT
for _ in 1 2; do
  (while :; do :; done) &
  loops+=($!)
done
declare -A passes=()
for k in $(seq "$rounds"); do
  start=$(date +%s)
  ctest --preset release -L hil --output-on-failure >"$out/round_$k.log" 2>&1 || true
  while read -r name; do passes[$name]=$((${passes[$name]:-0} + 1)); done < <(sed -n 's/.*Test *#[0-9]*: \([a-z_]*\) \.*   Passed.*/\1/p' "$out/round_$k.log")
  while read -r name; do passes[$name]=${passes[$name]:-0}; done < <(sed -n 's/.*Test *#[0-9]*: \([a-z_]*\) \.*\*\*\*.*/\1/p' "$out/round_$k.log")
  echo "round $k of $rounds: $(grep -c '   Passed' "$out/round_$k.log") passed, $(grep -c '\*\*\*' "$out/round_$k.log") failed, $(($(date +%s) - start)) s" >&2
done
{
  echo "# hil tests, $rounds rounds, two busy loops beside them ($(nproc) cores), $(date -u +%Y-%m-%d)"
  for name in $(printf '%s\n' "${!passes[@]}" | sort); do echo "$name ${passes[$name]}/$rounds"; done
} | tee "$out/summary.txt"
