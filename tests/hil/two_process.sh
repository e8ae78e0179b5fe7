#!/usr/bin/env bash
# erm-ecu and erm-sim serve as two processes on a real CAN interface (vcan) and the shared-memory
# camera (issue 19), checked against the in-process run:
#   lockstep, scenarios 1 and 6 with bo: the vehicle's outcome (end, ticks, trigger) equals
#     erm-sim ecu's, every tick had its command, and erm-ecu's candump log is erm-sim ecu's line
#     for line (time, ID, data); canmatrix decodes it to the in-process run's telemetry;
#   real time, 200 ticks: erm-ecu's deadline misses and capture-to-bus latency, reported (no time
#     is asserted: the machine is shared, or a VM under TCG).
# The runs (two_process_run.sh) need a vcan: natively where ERM_VCAN_IFACE names one (`ip link add
# dev vcan0 type vcan && ip link set vcan0 up`), else in the HIL VM (toolchain/hil/vm.sh: qemu
# booting Debian's kernel, about 100 s here); the checks run here. ERM_HIL_VM=0 skips the VM
# (exit 77, CTest: skipped).
# usage: two_process.sh BIN_DIR REPO
set -u
bin="$1"
repo="$2"
source "$repo/tests/cli/checks.sh"
source "$repo/tests/hil/hil_lib.sh"
cd "$repo" || exit 1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

ule_of() {  # ule_of SCENARIO: the calibrated ULe of its location, as erm-sim ecu reads it
  ule_at "$(python3 -c 'import json,sys; print(json.load(open("sim/scenarios/scenario_%s.json" % sys.argv[1]))["location"])' "$1")"
}
ules=("1=$(ule_of 1)" "6=$(ule_of 6)")
run_on_vcan two_process two_process_run.sh "$bin" "$work/out" "${ules[@]}"
echo "two_process: the runs exited $?"
out="$work/out"

for s in 1 6; do
  check "scenario $s: erm-sim serve exits 0" test "$(cat "$out/ecu${s}_serve.status" 2>/dev/null)" = 0 || cat "$out/serve$s.err"
  check "scenario $s: erm-ecu exits 0" test "$(cat "$out/ecu$s.status" 2>/dev/null)" = 0 || cat "$out/ecu$s.err"
  for key in end ticks success; do
    check "scenario $s: same $key as in one process" test "$(json_field "$out/serve$s.json" $key)" = "$(json_field "$out/inproc$s.json" $key)"
  done
  check "scenario $s: same trigger distance" \
    test "$(json_field "$out/serve$s.json" at_trigger.centre_m)" = "$(json_field "$out/inproc$s.json" trigger_centre_m)"
  check "scenario $s: no tick without its command" test "$(json_field "$out/serve$s.json" actuator_missing)" = 0
  check "scenario $s: no stale command" test "$(json_field "$out/serve$s.json" actuator_stale)" = 0
  check "scenario $s: erm-ecu ticked once per vehicle tick" \
    test "$(json_field "$out/ecu$s.json" ticks)" = "$(json_field "$out/serve$s.json" vehicle_ticks)"
  check "scenario $s: erm-ecu's bus log is the in-process node's, line for line" \
    diff -q <(cut -d' ' -f1,3 "$out/ecu$s.log") <(cut -d' ' -f1,3 "$out/inproc$s.log")
  decoded=$(/usr/bin/python3 tests/bus/check_candump.py --dbc runtime/codec/erm.dbc --log "$out/ecu$s.log" \
    --telemetry "$out/inproc$s.csv" --lockstep --times 2>/dev/null)
  check "scenario $s: canmatrix decodes erm-ecu's log to the in-process telemetry" one_line_naming "$decoded" "match the telemetry"
  # The same bus as candump recorded it (an outside logger, real time stamps).
  decoded=$(/usr/bin/python3 tests/bus/check_candump.py --dbc runtime/codec/erm.dbc --log "$out/candump$s.log" \
    --telemetry "$out/inproc$s.csv" --lockstep 2>/dev/null)
  check "scenario $s: canmatrix decodes candump -L's record to the in-process telemetry" one_line_naming "$decoded" "match the telemetry"
done
check "real time: erm-sim serve exits 0" test "$(cat "$out/rt_serve.status" 2>/dev/null)" = 0
check "real time: erm-ecu ends on SIGTERM with its summary (exit 0)" test "$(cat "$out/rt.status" 2>/dev/null)" = 0
check "real time: an actuator command every erm tick" test "$(json_field "$out/rt.json" actuator_sent)" = "$(json_field "$out/rt.json" ticks)"
check "real time: latency measured" test "$(json_field "$out/rt.json" latency_ms.samples)" != 0
echo "real time (vehicle 200 ticks, erm $(json_field "$out/rt.json" ticks)): capture to bus median $(json_field "$out/rt.json" latency_ms.median) ms," \
  "p99 $(json_field "$out/rt.json" latency_ms.p99) ms, max $(json_field "$out/rt.json" latency_ms.max) ms;" \
  "deadline misses $(json_field "$out/rt.json" deadline_misses); vehicle: held $(json_field "$out/rt_serve.json" actuator_held)," \
  "missing $(json_field "$out/rt_serve.json" actuator_missing)"
[ -n "${ERM_HIL_KEEP:-}" ] && cp -r "$out" "$ERM_HIL_KEEP"
finish
