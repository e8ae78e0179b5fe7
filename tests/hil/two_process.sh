#!/usr/bin/env bash
# erm-ecu and erm-sim serve as two processes on a real CAN interface (vcan) and the shared-memory
# camera (issue 19), checked against the in-process run:
#   lockstep, scenarios 1 and 6 with bo: the vehicle's outcome (end, ticks, trigger) equals
#     erm-sim ecu's, every tick had its command, and erm-ecu's candump log is erm-sim ecu's line
#     for line (time, ID, data); canmatrix decodes it to the in-process run's telemetry;
#   real time, 200 ticks: erm-ecu's deadline misses and capture-to-bus latency, reported (no time
#     is asserted: the machine is shared, or a VM under TCG).
# Needs a vcan: natively `ip link add dev vcan0 type vcan && ip link set vcan0 up`, or the HIL VM.
# usage: two_process.sh BIN_DIR REPO [IFACE]   (IFACE: else $ERM_VCAN_IFACE; exit 77 = not run)
set -u
bin="$1"
repo="$2"
iface="${3:-${ERM_VCAN_IFACE:-}}"
if [ -z "$iface" ]; then
  echo "two_process: not run: no vcan interface here (ERM_VCAN_IFACE unset; the HIL VM runs it)"
  exit 77
fi
source "$repo/tests/cli/checks.sh"
cd "$repo" || exit 1
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$work"' EXIT
field() {  # field FILE KEY.SUBKEY: a value of a JSON file ("null" when absent)
  python3 -c 'import json,sys
v=json.load(open(sys.argv[1]))
for k in sys.argv[2].split("."): v = v.get(k) if isinstance(v, dict) else None
print(json.dumps(v))' "$1" "$2"
}
listening() {  # listening ERR_FILE: waits (30 s at most) until erm-ecu says it listens on the bus
  for _ in $(seq 300); do grep -q "listening on" "$1" 2>/dev/null && return 0; sleep 0.1; done
  return 1
}
ule_of() {  # ule_of SCENARIO: the calibrated ULe of its location, as erm-sim ecu reads it
  python3 -c 'import json,sys
loc=json.load(open("sim/scenarios/scenario_%s.json" % sys.argv[1]))["location"]
print(repr(json.load(open("runtime/models/vae.thresholds.json"))["locations"][loc]["ule"]))' "$1"
}

for s in 1 6; do
  ule=$(ule_of "$s")
  channel="erm-hil-$s-$$"
  "$bin/erm-sim" ecu --scenario "$s" --log "$work/inproc$s.log" --telemetry "$work/inproc$s.csv" --json >"$work/inproc$s.json"
  "$bin/erm-ecu" --set "detector.ule=$ule" --can "$iface" --camera "shm:$channel" --lockstep --log "$work/ecu$s.log" \
    --json >"$work/ecu$s.json" 2>"$work/ecu$s.err" &
  ecu=$!
  check "scenario $s: erm-ecu listens" listening "$work/ecu$s.err"
  timeout 600 "$bin/erm-sim" serve --can "$iface" --camera "shm:$channel" --scenario "$s" --json >"$work/serve$s.json" 2>"$work/serve$s.err"
  served=$?
  wait "$ecu"
  ecu_status=$?
  check "scenario $s: serve exits 0" test "$served" -eq 0 || cat "$work/serve$s.err"
  check "scenario $s: erm-ecu exits 0" test "$ecu_status" -eq 0 || cat "$work/ecu$s.err"
  check "scenario $s: same end" test "$(field "$work/serve$s.json" end)" = "$(field "$work/inproc$s.json" end)"
  check "scenario $s: same ticks" test "$(field "$work/serve$s.json" ticks)" = "$(field "$work/inproc$s.json" ticks)"
  check "scenario $s: same trigger distance" \
    test "$(field "$work/serve$s.json" at_trigger.centre_m)" = "$(field "$work/inproc$s.json" trigger_centre_m)"
  check "scenario $s: no tick without its command" test "$(field "$work/serve$s.json" actuator_missing)" = 0
  check "scenario $s: no stale command" test "$(field "$work/serve$s.json" actuator_stale)" = 0
  check "scenario $s: erm-ecu ticked once per vehicle tick" \
    test "$(field "$work/ecu$s.json" ticks)" = "$(field "$work/serve$s.json" vehicle_ticks)"
  check "scenario $s: erm-ecu's bus log is the in-process node's, line for line" \
    diff <(cut -d' ' -f1,3 "$work/ecu$s.log") <(cut -d' ' -f1,3 "$work/inproc$s.log")
  out=$(/usr/bin/python3 tests/bus/check_candump.py --dbc runtime/codec/erm.dbc --log "$work/ecu$s.log" \
    --telemetry "$work/inproc$s.csv" --lockstep 2>/dev/null)
  check "scenario $s: canmatrix decodes erm-ecu's log to the telemetry" one_line_naming "$out" "match the telemetry"
done

# Real time: 200 ticks (10 s) of scenario 1, both on CLOCK_MONOTONIC.
ule=$(ule_of 1)
"$bin/erm-ecu" --set "detector.ule=$ule" --can "$iface" --camera "shm:erm-hil-rt-$$" --ticks 200 --json >"$work/rt.json" 2>"$work/rt.err" &
ecu=$!
check "real time: erm-ecu listens" listening "$work/rt.err"
timeout 120 "$bin/erm-sim" serve --can "$iface" --camera "shm:erm-hil-rt-$$" --scenario 1 --realtime --ticks 200 --json >"$work/rt_serve.json" 2>&1
wait "$ecu"
check "real time: erm-ecu ran 200 ticks" test "$(field "$work/rt.json" ticks)" = 200
check "real time: an actuator command every tick" test "$(field "$work/rt.json" actuator_sent)" = 200
check "real time: latency measured" test "$(field "$work/rt.json" latency_ms.samples)" -gt 0
echo "real time (erm-ecu on $iface, 200 ticks): capture to bus median $(field "$work/rt.json" latency_ms.median) ms," \
  "p99 $(field "$work/rt.json" latency_ms.p99) ms, max $(field "$work/rt.json" latency_ms.max) ms;" \
  "deadline misses $(field "$work/rt.json" deadline_misses); vehicle: held $(field "$work/rt_serve.json" actuator_held)," \
  "missing $(field "$work/rt_serve.json" actuator_missing)"
finish
