#!/bin/sh
# Smoke test of the HIL VM, run inside it (busybox sh) by
#   toolchain/hil/vm.sh --bin build/release/bin --out /tmp/hil-smoke -- toolchain/hil/smoke_guest.sh
# vcan0 carries frames, and erm-ecu opens a CAN socket there (AF_CAN works).
# Prints "smoke: N passed, M failed"; exits non-zero on any failure.
passed=0 failed=0
check() {  # check NAME COMMAND...
  name=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "ok: $name"; else failed=$((failed + 1)); echo "FAIL: $name"; fi
}

check "vcan0 exists" ip link show vcan0

candump -L vcan0 >"$ERM_OUT/candump.log" &
dump=$!
sleep 0.5  # candump binds before the frames go out
for f in 123#DEADBEEF 124#0102 7FF#; do cansend vcan0 "$f"; done
sleep 0.5
kill "$dump"
wait "$dump" 2>/dev/null
cat "$ERM_OUT/candump.log"
check "candump saw the 3 frames" test "$(wc -l <"$ERM_OUT/candump.log")" -eq 3
check "the frames' data" grep -q "vcan0 123#DEADBEEF" "$ERM_OUT/candump.log"

check "erm-ecu --check exits 0" "$ERM_BIN/erm-ecu" --set detector.ule=25 --check

# No camera ever comes: erm-ecu says it listens on vcan0, waits ~10 s for the channel, and fails
# with one line naming it. That, not "Address family not supported", shows AF_CAN works.
"$ERM_BIN/erm-ecu" --set detector.ule=25 --can vcan0 --camera shm:none --ticks 1 >"$ERM_OUT/ecu.out" 2>"$ERM_OUT/ecu.err"
ecu=$?
cat "$ERM_OUT/ecu.err"
check "erm-ecu listens on vcan0" grep -q "listening on vcan0" "$ERM_OUT/ecu.err"
check "then fails (exit $ecu) with one line naming the channel" \
  sh -c "[ $ecu -ne 0 ] && tail -n 1 '$ERM_OUT/ecu.err' | grep -q \"camera '/none'\""
check "no 'Address family not supported'" sh -c "! grep -qi 'address family' '$ERM_OUT/ecu.err'"

echo "smoke: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
