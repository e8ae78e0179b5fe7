#!/usr/bin/env bash
# erm-sim ecu end to end: the firmware node and the simulated vehicle in one process run one
# scenario in lockstep and report it; erm-ecu's configuration file and --set are validated with
# one-line errors naming the file, line, parameter and value; telemetry (streamed) and
# transitions are written; a killed run keeps its telemetry; runs repeat.
# usage: test_erm_sim_ecu.sh BIN_DIR SOURCE_DIR   (run from anywhere; paths are resolved here)
set -u
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
cd "$2" || exit 1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bin="$work/erm-sim-ecu"  # one word for "erm-sim ecu", so each check reads as before
printf '#!/bin/sh\nexec "%s" ecu "$@"\n' "$1/erm-sim" >"$bin"
chmod +x "$bin"
json_field() {  # json_field JSON KEY: the value of a top-level key
  python3 -c 'import json,sys; v=json.loads(sys.argv[1])[sys.argv[2]]; print(json.dumps(v) if not isinstance(v, str) else v)' "$1" "$2"
}

check "help" bash -c "\"$bin\" --help | grep -q -- --print-config"
table=$("$bin" --config runtime/ecu/erm-ecu.conf --print-config)
for name in model.path detector.ule detector.window detector.arm_when_steady failsafe.vehicle_timeout_ms response.responder response.length_scale failsafe.policy_timeout_ms loop.period_ms rt.fifo_priority; do
  check "print-config lists $name" grep -qF "$name = " <<<"$table"
done
ule_a=$(python3 -c 'import json; print(repr(json.load(open("runtime/models/vae.thresholds.json"))["locations"]["A"]["ule_product"]))')
check "print-config: the product detector's ULe of location A from the thresholds file ($ule_a)" grep -qF "detector.ule = $ule_a" <<<"$table"

# A run: scenario 1 with full brake at the detector's trigger, lockstep.
out=$("$bin" --config runtime/ecu/erm-ecu.conf --set response.responder=brake --scenario 1 --json \
  --telemetry "$work/t.csv" --transitions "$work/tr.json")
check "run: JSON summary" test -n "$out"
ticks=$(json_field "$out" ticks)
check "run: ticks > 20" test "$ticks" -gt 20
check "run: lockstep" test "$(json_field "$out" mode)" = lockstep
check "run: Test 1" test "$(json_field "$out" test)" = test1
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
err=$("$bin" --set loop.period_ms=40 2>&1 >/dev/null); status=$?
check "a loop period the vehicle does not follow: exit 2" test "$status" -eq 2
check "a loop period the vehicle does not follow: one line" one_line_naming "$err" loop.period_ms "50 ms per tick" 40

# Telemetry is streamed (issue 18 item 9): a run killed half-way keeps what it recorded in
# OUT.partial, at least every chunk of 100 ticks flushed before the kill; SIGHUP ends a run like SIGTERM,
# with everything written.
rows() { if [ -f "$1" ]; then wc -l <"$1"; else echo 0; fi; }
wait_rows() {  # wait_rows FILE N: until FILE has N lines (at most 60 s)
  for _ in $(seq 600); do [ "$(rows "$1")" -ge "$2" ] && return 0; sleep 0.1; done; return 1
}
"$bin" --scenario 1 --realtime --ticks 2000 --telemetry "$work/killed.csv" >/dev/null 2>&1 &
pid=$!
check "killed run: the first chunk reaches the disk while running" wait_rows "$work/killed.csv.partial" 101
kill -9 "$pid"; wait "$pid" 2>/dev/null
check "killed run: OUT.partial kept" test -f "$work/killed.csv.partial"
check "killed run: its header" bash -c "head -1 '$work/killed.csv.partial' | grep -q '^tick,time_ns,state'"
check "killed run: at least the first chunk kept" test "$(rows "$work/killed.csv.partial")" -ge 101
check "killed run: no OUT pretending to be whole" test ! -e "$work/killed.csv"
"$bin" --scenario 1 --realtime --ticks 2000 --json --telemetry "$work/hup.json" >"$work/hup.out" 2>/dev/null &
pid=$!
wait_rows "$work/hup.json.partial" 2
sleep 0.5
kill -HUP "$pid"; wait "$pid"; status=$?
check "SIGHUP: the run ends cleanly (exit 0)" test "$status" -eq 0
hup_ticks=$(json_field "$(cat "$work/hup.out")" ticks)
check "SIGHUP: stopped early" test "$hup_ticks" -lt 2000
check "SIGHUP: the telemetry renamed into place" test -f "$work/hup.json" -a ! -e "$work/hup.json.partial"
check "SIGHUP: one JSON record per tick" python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert len(r)==int(sys.argv[2]), (len(r), sys.argv[2])" "$work/hup.json" "$hup_ticks"

# Outputs (issue 18): a write error is an error, and the path is tried before the run.
if full_device "$work/full"; then
  err=$("$bin" --scenario 1 --ticks 40 --telemetry "$work/full" 2>&1 >/dev/null); status=$?
  check "telemetry on a full disk: exit 1" test "$status" -eq 1
  check "telemetry on a full disk: one line naming it" one_line_naming "$err" "$work/full" "write failed" "No space left on device"
  check "telemetry on a full disk: the device is still there" test -c "$work/full"
else
  echo "(not root: full-disk checks skipped)"
fi
# A bad output path fails before the model is even loaded: the error names the path, not the model.
err=$("$bin" --scenario 1 --set model.path="$work/none.ermq" --transitions "$work/no/such/dir/tr.csv" 2>&1 >/dev/null); status=$?
check "bad transitions path: refused before the run" one_line_naming "$err" "no/such/dir/tr.csv" "cannot write"
err=$("$bin" --scenario 1 --ticks 2 --telemetry "$work/same.csv" --transitions "$work/./same.csv" 2>&1 >/dev/null); status=$?
check "telemetry and transitions on one path: exit 2" test "$status" -eq 2
check "telemetry and transitions on one path: one line" one_line_naming "$err" --transitions --telemetry same.csv
check "telemetry and transitions on one path: nothing written" test ! -e "$work/same.csv"

# Inputs: directories and endless files are refused by name, never read as empty or forever.
mkdir -p "$work/adir"
err=$("$bin" --config "$work/adir" 2>&1 >/dev/null); status=$?
check "config is a directory: exit 1" test "$status" -eq 1
check "config is a directory: one line naming it" one_line_naming "$err" "$work/adir" "is a directory"
err=$( (ulimit -v 2000000; timeout 20 "$bin" --config /dev/zero) 2>&1 >/dev/null); status=$?
check "config /dev/zero: refused at once" one_line_naming "$err" /dev/zero "not a regular file"
err=$("$bin" --set model.path="$work/adir" 2>&1 >/dev/null)
check "model is a directory: one line naming it" one_line_naming "$err" "$work/adir" "is a directory"
err=$("$bin" --scenario "$work/adir" 2>&1 >/dev/null)
check "scenario is a directory: one line naming it" one_line_naming "$err" "$work/adir" "is a directory"
err=$("$bin" --thresholds "$work/adir" 2>&1 >/dev/null)
check "thresholds is a directory: one line naming it" one_line_naming "$err" "$work/adir" "is a directory"
err=$( (ulimit -v 2000000; timeout 20 "$bin" --scenario /dev/zero) 2>&1 >/dev/null)
check "scenario /dev/zero: refused at once" one_line_naming "$err" /dev/zero "not a regular file"

# The thresholds file: its format, detector.ule's range, the scenario's location, and the
# product detector's block (the ULe belongs to the detector it was calibrated for).
block='"product_detector": {"name": "corridor+persist3of3", "signal": "corridor", "rule": "persistence", "window_size": 15, "median_window": 1, "persistence_count": 3, "persistence_window": 3}'
printf '{"format": "erm-thresholds/1", %s, "locations": {"B": {"ule_product": 4}}}\n' "$block" > "$work/only_b.json"
err=$("$bin" --scenario 1 --thresholds "$work/only_b.json" 2>&1 >/dev/null); status=$?
check "thresholds without the scenario's location: exit 1" test "$status" -eq 1
check "thresholds without the scenario's location: one line naming file and location" \
  one_line_naming "$err" only_b.json "no location 'A'"
check "thresholds without the scenario's location: not map::at" lacks "$err" "map::at"
printf '{"format": "erm-thresholds/1", %s, "locations": {"A": {"ule_product": 20000}}}\n' "$block" > "$work/huge.json"
err=$("$bin" --scenario 1 --thresholds "$work/huge.json" 2>&1 >/dev/null); status=$?
check "ULe beyond detector.ule's range: refused naming the field" one_line_naming "$err" huge.json locations.A.ule_product "[0, 12288]"
printf '{"locations": {"A": {"ule_product": 4}}}\n' > "$work/no_format.json"
err=$("$bin" --scenario 1 --thresholds "$work/no_format.json" 2>&1 >/dev/null)
check "thresholds without format: refused" one_line_naming "$err" no_format.json "missing field 'format'"
printf '{"format": "erm-thresholds/1", %s, "locations": {"A": {"ule_product": 4}}}\n' "${block/\"persistence_count\": 3/\"persistence_count\": 2}" > "$work/other_detector.json"
err=$("$bin" --scenario 1 --thresholds "$work/other_detector.json" 2>&1 >/dev/null); status=$?
check "thresholds calibrated for another detector: exit 1" test "$status" -eq 1
check "thresholds calibrated for another detector: one line naming the field" \
  one_line_naming "$err" other_detector.json product_detector.persistence_count "re-calibrate"
printf '{"format": "erm-thresholds/1", "locations": {"A": {"ule": 40}}}\n' > "$work/no_block.json"
err=$("$bin" --scenario 1 --thresholds "$work/no_block.json" 2>&1 >/dev/null)
check "product thresholds without their block: refused" one_line_naming "$err" no_block.json "missing field 'product_detector'"
table=$("$bin" --scenario 1 --thresholds "$work/no_block.json" --set detector.signal=whole_frame,detector.rule=extrapolate --print-config 2>&1)
check "the paper's rule reads the key ule (no block needed)" grep -qF "detector.ule = 40" <<<"$table"
err=$("$bin" --scenario 1 --set detector.median=5 2>&1 >/dev/null)
check "a detector the file has no ULe for: one line naming detector.ule" one_line_naming "$err" detector.ule "not set"

# --set refuses a name given twice, as the file does.
err=$("$bin" --set detector.window=15,detector.window=16 2>&1 >/dev/null); status=$?
check "--set twice: exit 1" test "$status" -eq 1
check "--set twice: one line" one_line_naming "$err" --set detector.window twice

# A byte-order mark at the start of the file is skipped; inside a name it shows, escaped.
printf '\xef\xbb\xbfdetector.window = 15\n' > "$work/bom.conf"
table=$("$bin" --config "$work/bom.conf" --print-config 2>&1); status=$?
check "config with a byte-order mark: read" test "$status" -eq 0
check "config with a byte-order mark: its value applied" grep -qF "detector.window = 15" <<<"$table"
printf 'detector.window = 15\n\xef\xbb\xbfdetector.horizon = 7\n' > "$work/bom2.conf"
err=$("$bin" --config "$work/bom2.conf" 2>&1 >/dev/null)
check "a byte-order mark inside a name is shown" one_line_naming "$err" "bom2.conf:2" '\u{feff}detector.horizon'

# Values in errors: escaped (one line) and cut (not a megabyte).
long=$(head -c 100000 /dev/zero | tr '\0' x)  # one argument may hold at most 128 KiB
err=$("$bin" --set "response.responder=$long" 2>&1 >/dev/null)
check "a long value is cut in the error" test "$(line_length "$err")" -lt 300
check "a long value is cut with an ellipsis" one_line_naming "$err" response.responder "…"
err=$("$bin" --set "response.responder=$(printf 'a\nb')" 2>&1 >/dev/null)
check "a newline in a value keeps the error one line" one_line_naming "$err" response.responder 'a\nb'

# erm-sim serve, the vehicle as its own process: its start-up errors (the runs need a vcan:
# tests/hil/two_process.sh).
serve="$1/erm-sim"
check "serve: help names --can and --camera" bash -c "\"$serve\" serve --help | grep -q -- '--camera shm:NAME'"
err=$("$serve" serve 2>&1 >/dev/null); status=$?
check "serve without --can: exit 2, one line" bash -c "[ $status -eq 2 ] && [ $(wc -l <<<"$err") -eq 1 ]"
err=$("$serve" serve --can vcan0 --camera /dev/shm/x 2>&1 >/dev/null); status=$?
check "serve --camera without shm: exit 2, names the value" bash -c "[ $status -eq 2 ] && grep -qF /dev/shm/x <<<'$err'"
for camera in shm:a/b shm:; do
  err=$(timeout 5 "$serve" serve --can ermnone0 --camera "$camera" 2>&1 >/dev/null); status=$?
  check "serve --camera $camera: refused before the CAN port (exit 2)" test "$status" -eq 2
done
err=$(timeout 5 "$serve" serve --can ermnone0 --log /nonexistent-dir/x.log 2>&1 >/dev/null); status=$?
check "serve --log in no directory: refused before the CAN port (exit 2)" test "$status" -eq 2
err=$("$serve" serve --can vcan0 --speed 25 2>&1 >/dev/null); status=$?
check "serve --speed 25: exit 2" test "$status" -eq 2
for bad in 5:7 5 -1:0 5:x "" 99999999999999999999999:1 1:99999999999999999999999 +5:1 5:+1 5:1:1; do
  err=$("$serve" serve --can vcan0 --policy-silence "$bad" 2>&1 >/dev/null); status=$?
  check "serve --policy-silence '$bad': exit 2, one line naming it" \
    bash -c "[ $status -eq 2 ] && [ $(wc -l <<<"$err") -eq 1 ] && grep -qF -- '--policy-silence' <<<'$err'"
done
for bad in 5:7 5:x 99999999999999999999999:1; do
  err=$("$serve" serve --can vcan0 --realtime --camera-freeze "$bad" 2>&1 >/dev/null); status=$?
  check "serve --camera-freeze '$bad': exit 2, one line naming it" \
    bash -c "[ $status -eq 2 ] && [ $(wc -l <<<"$err") -eq 1 ] && grep -qF -- '--camera-freeze' <<<'$err'"
done
err=$(timeout 5 "$serve" serve --can ermnone0 --camera-freeze 50:6 2>&1 >/dev/null); status=$?
check "serve --camera-freeze in lockstep: refused before the CAN port (exit 2), naming --realtime" \
  bash -c "[ $status -eq 2 ] && grep -qF -- '--realtime' <<<'$err'"
err=$("$serve" serve --can ermnone0 --camera shm:erm-test-serve 2>&1 >/dev/null); status=$?
check "serve on no such CAN interface: exit 1, one line naming it" \
  bash -c "[ $status -eq 1 ] && [ $(wc -l <<<"$err") -eq 1 ] && grep -qF \"socketcan 'ermnone0'\" <<<\"$err\""
check "serve left no camera channel behind" test ! -e /dev/shm/erm-test-serve

# Issue 29: outputs never share a file; the log's write errors fail the run; --set and
# --config repeat and merge; any other option given twice is refused.
err=$("$bin" --scenario 1 --telemetry "$work/a.csv" --log "$work/./a.csv" 2>&1 >/dev/null); status=$?
check "--log the same file as --telemetry: exit 2" test "$status" -eq 2
check "--log the same file as --telemetry: one line naming both" one_line_naming "$err" --log --telemetry
ln -s "$work/t.csv" "$work/link.csv"
err=$("$bin" --scenario 1 --transitions "$work/t.csv" --log "$work/link.csv" 2>&1 >/dev/null); status=$?
check "--log a link to --transitions' file: refused" one_line_naming "$err" --log --transitions
echo "a good old log" >"$work/old.log"
err=$( (ulimit -f 8; trap '' XFSZ; "$bin" --scenario 1 --log "$work/old.log") 2>&1 >/dev/null); status=$?
check "a log that cannot be written whole: exit 1" test "$status" -eq 1
check "a log that cannot be written whole: one line naming it and why" one_line_naming "$err" "--log '$work/old.log'" "File too large"
check "a log that cannot be written whole: the old log untouched" grep -qx "a good old log" "$work/old.log"
table=$("$bin" --scenario 1 --set detector.window=12 --set detector.horizon=6 --print-config 2>&1)
check "two --set lists merge" grep -qF "detector.horizon = 6" <<<"$table"
check "two --set lists merge (the first's too)" grep -qF "detector.window = 12" <<<"$table"
err=$("$bin" --scenario 1 --scenario 2 --print-config 2>&1 >/dev/null); status=$?
check "an option given twice: exit 2, one line naming it" one_line_naming "$err" "--scenario: given twice"

finish
