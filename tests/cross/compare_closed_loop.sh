#!/usr/bin/env bash
# Scenario 1's closed loop in lockstep (erm-sim ecu, Test 1) on x86-64 and on aarch64 (under
# qemu): the same outcome, and every tick's telemetry record the same -- bit for bit, floating
# point included. Only what measures the machine differs and is left out: compute_us in the
# telemetry, tick_ms_* in the summary.
# usage: compare_closed_loop.sh HOST_ERM_SIM OUT_DIR EMULATOR... AARCH64_ERM_SIM
# Exit 77 (skipped) when the host's erm-sim is missing (build the release tree first).
set -euo pipefail
host_sim=$1 out=$2
shift 2
[ -x "$host_sim" ] || { echo "no host erm-sim at $host_sim: build the release tree first (make release)"; exit 77; }
mkdir -p "$out"
run=(ecu --scenario 1 --speed 20 --seed 1)
"$host_sim" "${run[@]}" --telemetry "$out/x86_64.csv" --json >"$out/x86_64.json"
"$@" "${run[@]}" --telemetry "$out/aarch64.csv" --json >"$out/aarch64.json"
python3 - "$out" <<'PY'
import csv, json, sys
out = sys.argv[1]
def rows(arch):
    with open(f"{out}/{arch}.csv") as f:
        return [{k: v for k, v in r.items() if k != "compute_us"} for r in csv.DictReader(f)]
def summary(arch):
    with open(f"{out}/{arch}.json") as f:
        return {k: v for k, v in json.load(f).items() if not k.startswith("tick_ms")}
x, a = rows("x86_64"), rows("aarch64")
sx, sa = summary("x86_64"), summary("aarch64")
failures = 0
def check(name, ok, detail=""):
    global failures
    print(("ok    " if ok else "FAIL  ") + name + ("" if ok else ": " + detail))
    failures += not ok
check("the run ends as on x86-64", sx["end"] == sa["end"] and sx["success"] == sa["success"],
      f'{sx["end"]} vs {sa["end"]}')
check("the same summary (outcome, trigger distance, responses, frames)", sx == sa,
      "; ".join(f"{k}: {sx.get(k)} vs {sa.get(k)}" for k in sorted(set(sx) | set(sa)) if sx.get(k) != sa.get(k)))
check("the same number of ticks", len(x) == len(a), f"{len(x)} vs {len(a)}")
differing = [i for i, (p, q) in enumerate(zip(x, a)) if p != q]
detail = ""
if differing:
    i = differing[0]
    detail = f"{len(differing)} ticks differ, first tick {x[i]['tick']}: " + ", ".join(
        f"{k} {x[i][k]} vs {a[i][k]}" for k in x[i] if x[i][k] != a[i][k])
check(f"every tick's record bit-identical ({len(x)} ticks: e_t, margin, action, state, step, flags)", not differing, detail)
print(f"scenario 1: {sa['end']} after {sa['ticks']} ticks, {sa['responses']} response(s), on both")
sys.exit(1 if failures else 0)
PY
