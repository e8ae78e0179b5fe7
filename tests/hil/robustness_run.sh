#!/bin/sh
# The runs of tests/hil/robustness.sh on a vcan (POSIX sh for the HIL VM; the checks run on the
# host): issue 29's cases that need a CAN socket, each into OUT/NAME.{status,err} (and .json):
#   name_ecu, name_serve   a camera name with a '/' (refused before the bus is opened)
#   fifo_ecu, fifo_serve   a FIFO planted at the camera's name (refused at once, no hang)
#   mode_ecu, mode_serve   an object anyone may write at the camera's name (refused)
#   full_ecu, full_serve   --log on a 16 KB file system (the run fails naming the log; the old
#                          log there, old.log, survives as it was)
#   stale                  serve killed with SIGKILL leaves its channel; the next serve takes it
#                          over, drives, and removes it at its end (OUT/stale_after: the names left)
# usage: robustness_run.sh BIN_DIR IFACE OUT ULE   (run from the repository's root)
set -u
# shellcheck disable=SC2086 # $ecu and $serve: word lists
bin="$1" iface="$2" out="$3" ule="$4"
mkdir -p "$out"
# Word lists (no value has a space): timeout runs programs, not functions.
ecu="$bin/erm-ecu --camera-wait 300 --set detector.ule=$ule --can $iface"
serve="$bin/erm-sim serve --can $iface --scenario 1"
record() {  # record NAME COMMAND...: at most 60 s; status, stderr and stdout kept
  name=$1
  shift
  timeout 60 "$@" >"$out/$name.json" 2>"$out/$name.err"
  echo "$?" >"$out/$name.status"
}

record name_ecu $ecu --camera shm:a/b
record name_serve $serve --camera shm:a/b

mkfifo /dev/shm/erm-fifo
record fifo_ecu $ecu --camera shm:erm-fifo
record fifo_serve $serve --camera shm:erm-fifo
rm -f /dev/shm/erm-fifo

: >/dev/shm/erm-mode
chmod 0666 /dev/shm/erm-mode
record mode_ecu $ecu --camera shm:erm-mode
record mode_serve $serve --camera shm:erm-mode
rm -f /dev/shm/erm-mode

# A full disk: 16 KB hold about 270 log lines, a run of 200 ticks writes about 1,000.
mkdir -p /tmp/small
mount -t tmpfs -o size=16k tmpfs /tmp/small
echo "an old log" >/tmp/small/ecu.log
echo "an old log" >/tmp/small/serve.log
$ecu --camera shm:erm-full --ticks 200 --log /tmp/small/ecu.log --json >"$out/full_ecu.json" 2>"$out/full_ecu.err" &
pid=$!
i=0
until grep -q "listening on" "$out/full_ecu.err" 2>/dev/null || [ $i -ge 1200 ]; do sleep 0.1; i=$((i + 1)); done
$serve --camera shm:erm-full --realtime --ticks 220 --log /tmp/small/serve.log --json >"$out/full_serve.json" 2>"$out/full_serve.err"
echo "$?" >"$out/full_serve.status"
wait "$pid"
echo "$?" >"$out/full_ecu.status"
cp /tmp/small/ecu.log "$out/full_ecu_old.log"
cp /tmp/small/serve.log "$out/full_serve_old.log"
umount /tmp/small

$serve --camera shm:erm-stale --realtime >/dev/null 2>"$out/stale_first.err" &
pid=$!
i=0
until [ -e /dev/shm/erm-stale ] || [ $i -ge 1200 ]; do sleep 0.1; i=$((i + 1)); done
sleep 0.5
kill -KILL "$pid"
wait "$pid" 2>/dev/null
ls /dev/shm >"$out/stale_left"
record stale $serve --camera shm:erm-stale --realtime --ticks 40
ls /dev/shm >"$out/stale_after"
