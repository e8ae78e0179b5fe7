#!/bin/sh
# The runs of tests/hil/faults.sh on a vcan (POSIX sh for the HIL VM; the checks run on the host).
# erm-ecu runs in real time beside erm-sim serve; can-utils is the outside peer. Three erm-ecu
# runs, each with its own summary (NAME.json) and candump's record of the bus, error frames
# included (NAME.log):
#   busoff: CAN_ERR_BUSOFF, 1 s later CAN_ERR_RESTARTED, while the vehicle drives;
#   inject: the vehicle drives 1 s and stops (so that erm's counts are then the injector's); then
#     the frames given as arguments, in order (the host makes them: valid, repeated, out of
#     sequence, bad CRC, short, our own IDs), an extended ID and a CAN FD frame;
#   flood: cangen at full rate with random data on PolicyCommand's ID while the vehicle drives.
# usage: faults_run.sh BIN_DIR IFACE OUT ULE FRAME...   (run from the repository's root)
set -u
bin="$1" iface="$2" out="$3" ule="$4"
shift 4
mkdir -p "$out"

# CAN FD on the bus (MTU 72), so that an FD frame can be sent at all; erm's socket stays classic.
ip link set "$iface" down && ip link set "$iface" mtu 72 && ip link set "$iface" up

start() {  # start NAME TICKS: candump and erm-ecu (real time) for run NAME, then the vehicle
  candump -L "$iface,#FFFFFFFF" >"$out/$1.log" &  # ,#mask: error frames too
  dump=$!
  "$bin/erm-ecu" --camera-wait 300 --set "detector.ule=$ule" --can "$iface" --camera "shm:erm-hil-$1" --json >"$out/$1.json" 2>"$out/$1.err" &
  ecu=$!
  i=0
  until grep -q "listening on" "$out/$1.err" 2>/dev/null || [ $i -ge 1200 ]; do sleep 0.1; i=$((i + 1)); done  # 120 s at most
  "$bin/erm-sim" serve --can "$iface" --camera "shm:erm-hil-$1" --scenario 1 --realtime --ticks "$2" --json \
    >"$out/$1_serve.json" 2>"$out/$1_serve.err" &
  serve=$!
  i=0  # until the vehicle drives: its first policy commands are on the bus
  until [ "$(grep -c ' 110#' "$out/$1.log" 2>/dev/null)" -ge 5 ] || [ $i -ge 1200 ]; do sleep 0.1; i=$((i + 1)); done
}
# await_monitoring NAME: until erm's newest ActuatorCommand on the bus says monitoring (state 0),
# at most 200 of its commands (10 s of ticks) after the call, or 60 s if it sends none; the
# outcome into NAME_monitoring.status (0: seen).
await_monitoring() {
  n0=$(grep -c ' 120#' "$out/$1.log") i=0 seen=1
  while [ $i -lt 600 ]; do
    state=$(grep ' 120#' "$out/$1.log" | tail -n 1 | sed -n 's/.* 120#[0-9A-F]\{8\}\([0-9A-F]\{2\}\).*/\1/p')
    if [ -n "$state" ] && [ $((0x$state & 3)) -eq 0 ]; then seen=0; break; fi
    [ $(($(grep -c ' 120#' "$out/$1.log") - n0)) -lt 200 ] || break
    sleep 0.1
    i=$((i + 1))
  done
  echo "$seen" >"$out/$1_monitoring.status"
}
stop() {  # stop NAME: erm-ecu told to stop (its summary), candump ended
  sleep 0.5
  kill -TERM "$ecu"
  wait "$ecu"
  echo "$?" >"$out/$1.status"
  kill "$dump"
}

start busoff 240
await_monitoring busoff  # the precondition, observed (under TCG start-up takes a varying time)
cansend "$iface" 20000040#0000000000000000  # CAN_ERR_FLAG | CAN_ERR_BUSOFF
sleep 1
cansend "$iface" 20000100#0000000000000000  # CAN_ERR_FLAG | CAN_ERR_RESTARTED
wait "$serve"
echo "$?" >"$out/busoff_serve.status"
stop busoff

start inject 20
wait "$serve"
echo "$?" >"$out/inject_serve.status"
sleep 0.5
for frame in "$@"; do cansend "$iface" "$frame"; sleep 0.1; done
cansend "$iface" 00000110#0000000000000000                # an extended ID: the node's filter takes standard IDs
cansend "$iface" 110##000000000000000000000000000000000  # CAN FD, flags 0, 16 bytes: the node's socket is classic
echo "$?" >"$out/fd_sent.status"
stop inject

start flood 160
sleep 1
cangen "$iface" -g 0 -I 110 -L 8 -D r -n 20000 2>"$out/cangen.err"
echo "$?" >"$out/cangen.status"
wait "$serve"
echo "$?" >"$out/flood_serve.status"
stop flood
