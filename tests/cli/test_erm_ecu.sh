#!/usr/bin/env bash
# erm-ecu end to end: the firmware binary runs one scenario in lockstep on the in-process ports
# and reports it; its configuration file and --set are validated with one-line errors naming
# the file, line, parameter and value; telemetry and transitions are written; runs repeat.
# usage: test_erm_ecu.sh BIN_DIR SOURCE_DIR   (run from anywhere; paths are resolved here)
set -u
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
bin="$1/erm-ecu"
cd "$2" || exit 1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
json_field() {  # json_field JSON KEY: the value of a top-level key
  python3 -c 'import json,sys; v=json.loads(sys.argv[1])[sys.argv[2]]; print(json.dumps(v) if not isinstance(v, str) else v)' "$1" "$2"
}

check "help" bash -c "\"$bin\" --help | grep -q -- --print-config"
table=$("$bin" --config runtime/ecu/erm-ecu.conf --print-config)
for name in model.path detector.ule detector.window detector.arm_when_steady failsafe.vehicle_timeout_ms response.responder response.length_scale failsafe.policy_timeout_ms loop.period_ms rt.fifo_priority; do
  check "print-config lists $name" grep -qF "$name = " <<<"$table"
done
ule_a=$(python3 -c 'import json; print("%.4g" % json.load(open("runtime/models/vae.thresholds.json"))["locations"]["A"]["ule"])')
check "print-config: ULe of location A from the thresholds file ($ule_a)" grep -qF "detector.ule = $ule_a" <<<"$table"

# A run: scenario 1 with full brake at the detector's trigger, lockstep.
out=$("$bin" --config runtime/ecu/erm-ecu.conf --set response.responder=brake --scenario 1 --json \
  --telemetry "$work/t.csv" --transitions "$work/tr.json")
check "run: JSON summary" test -n "$out"
ticks=$(json_field "$out" ticks)
check "run: ticks > 20" test "$ticks" -gt 20
check "run: lockstep" test "$(json_field "$out" mode)" = lockstep
check "run: the detector triggered a response" test "$(json_field "$out" responses)" -ge 1
check "run: every actuator command accepted" test "$(json_field "$out" actuator_accepted)" -eq "$ticks"
check "run: none missing" test "$(json_field "$out" actuator_missing)" -eq 0
check "run: no frame rejected" test "$(json_field "$out" rejected_frames)" -eq 0
check "telemetry: a header and one row per tick" test "$(wc -l <"$work/t.csv")" -eq $((ticks + 1))
check "telemetry: the responding state appears" grep -q ",responding," "$work/t.csv"
check "transitions: JSON with detector_fired" grep -q '"detector_fired"' "$work/tr.json"
again=$("$bin" --config runtime/ecu/erm-ecu.conf --set response.responder=brake --scenario 1 --json)
check "run repeats (apart from timing)" test "$(json_field "$out" ticks) $(json_field "$out" end)" = "$(json_field "$again" ticks) $(json_field "$again" end)"

# Test 2's manual trigger from the test bench at 30 km/h.
out=$("$bin" --set response.responder=brake --scenario 1 --speed 30 --json)
check "manual trigger at 30 km/h: one response" test "$(json_field "$out" responses)" -eq 1
check "manual trigger at the scenario's 12 m (D5)" python3 -c "import sys; d=float(sys.argv[1]); assert 11.0 < d <= 12.0, d" "$(json_field "$out" trigger_centre_m)"

# Real time: a few ticks on CLOCK_MONOTONIC (no timing asserted here; that is erm-bench's job).
out=$("$bin" --scenario 1 --realtime --ticks 6 --json)
check "realtime: ran 6 ticks" test "$(json_field "$out" ticks)" -eq 6
check "realtime: mode" test "$(json_field "$out" mode)" = realtime

# Bad configuration: one line naming where, which parameter and the value; exit 1.
printf 'detector.window = 15\nresponse.length_scale = 0\n' > "$work/bad1.conf"
err=$("$bin" --config "$work/bad1.conf" --scenario 1 2>&1 >/dev/null); status=$?
check "bad value: exit 1" test "$status" -eq 1
check "bad value: one line naming file:line, parameter, value" one_line_naming "$err" "bad1.conf:2" response.length_scale "'0'"
printf 'detector.windw = 15\n' > "$work/bad2.conf"
err=$("$bin" --config "$work/bad2.conf" 2>&1 >/dev/null)
check "unknown parameter: one line naming it" one_line_naming "$err" "bad2.conf:1" detector.windw
printf 'detector.window = 15\ndetector.window = 16\n' > "$work/bad3.conf"
err=$("$bin" --config "$work/bad3.conf" 2>&1 >/dev/null)
check "parameter given twice: one line" one_line_naming "$err" "bad3.conf:2" detector.window twice
printf 'response.responder bo\n' > "$work/bad4.conf"
err=$("$bin" --config "$work/bad4.conf" 2>&1 >/dev/null)
check "line without '=': one line" one_line_naming "$err" "bad4.conf:1" "name = value"
err=$("$bin" --set response.responder=fly 2>&1 >/dev/null); status=$?
check "bad --set: exit 1, one line naming the parameter and value" one_line_naming "$err" --set response.responder "'fly'"
err=$("$bin" --set detector.horizon=2,detector.confirm=3 2>&1 >/dev/null)
check "cross-field check: confirm <= horizon" one_line_naming "$err" detector.confirm detector.horizon
err=$("$bin" --config "$work/missing.conf" 2>&1 >/dev/null)
check "missing config file: one line naming it" one_line_naming "$err" missing.conf
err=$("$bin" --set model.path="$work/none.ermq" 2>&1 >/dev/null); status=$?
check "missing model: exit 1, one line naming the file" one_line_naming "$err" none.ermq
err=$("$bin" --scenario 1 --ticks 2 --telemetry "$work/no/such/dir/t.csv" 2>&1 >/dev/null); status=$?
check "unwritable telemetry file: exit 1" test "$status" -eq 1
check "unwritable telemetry file: one line naming it" one_line_naming "$err" "no/such/dir/t.csv" "cannot write"
err=$("$bin" --speed 25 2>&1 >/dev/null); status=$?
check "bad speed: exit 2" test "$status" -eq 2

finish
