#!/bin/sh
# The runs of tests/hil/silence.sh on a vcan (POSIX sh for the HIL VM; the checks run on the host).
#   lockstep: RUNS runs of scenario 4 (seeds 1..RUNS), erm-ecu --lockstep beside erm-sim serve
#     --policy-silence 20:5 (no PolicyCommand on the last 5 ticks of every 20); erm-ecu's bus log
#     (simulation time) into OUT/silenceN.log;
#   killed: KILLS times erm-sim serve (policy ECU, camera writer, vehicle) is started in real
#     time, drives until erm has sent 3 more monitoring commands, and is killed with SIGKILL --
#     at a random point of its tick, sometimes while writing a camera frame; candump's record
#     into OUT/kill.log, erm-ecu's summary OUT/kill.json.
# usage: silence_run.sh BIN_DIR IFACE OUT ULE RUNS KILLS   (run from the repository's root)
set -u
bin="$1" iface="$2" out="$3" ule="$4" runs="$5" kills="$6"
mkdir -p "$out"
listening() {  # listening ERR_FILE (120 s at most)
  i=0
  until grep -q "listening on" "$1" 2>/dev/null || [ $i -ge 1200 ]; do sleep 0.1; i=$((i + 1)); done
}

seed=0
while [ $seed -lt "$runs" ]; do
  seed=$((seed + 1))
  "$bin/erm-ecu" --camera-wait 300 --set "detector.ule=$ule" --can "$iface" --camera "shm:erm-hil-silence-$seed" --lockstep \
    --log "$out/silence$seed.log" --json >"$out/silence$seed.json" 2>"$out/silence$seed.err" &
  ecu=$!
  listening "$out/silence$seed.err"
  "$bin/erm-sim" serve --can "$iface" --camera "shm:erm-hil-silence-$seed" --scenario 4 --seed "$seed" \
    --policy-silence 20:5 --json >"$out/silence${seed}_serve.json" 2>"$out/silence${seed}_serve.err"
  echo "$?" >"$out/silence${seed}_serve.status"
  wait "$ecu"
  echo "$?" >"$out/silence$seed.status"
done

log="$out/kill.log"
monitoring() { grep -c ' 120#[0-9A-F]\{8\}00' "$log" 2>/dev/null; }  # ActuatorCommands with state 0
failsafe() { grep -cE ' 120#00000080[0-9A-F][26AE]' "$log" 2>/dev/null; }  # ... the failsafe's: full brake, straight, state 2
candump -L "$iface" >"$log" &
dump=$!
"$bin/erm-ecu" --camera-wait 300 --set "detector.ule=$ule" --can "$iface" --camera shm:erm-hil-kill --json >"$out/kill.json" 2>"$out/kill.err" &
ecu=$!
listening "$out/kill.err"
rep=0 killed=0
while [ $rep -lt "$kills" ]; do
  rep=$((rep + 1))
  before=$(monitoring)
  "$bin/erm-sim" serve --can "$iface" --camera shm:erm-hil-kill --scenario 4 --realtime --json >/dev/null 2>>"$out/kill_serve.err" &
  serve=$!
  i=0  # until erm has sent 3 more monitoring commands (120 s at most)
  until [ "$(monitoring)" -ge $((before + 3)) ] || [ $i -ge 1200 ]; do sleep 0.1; i=$((i + 1)); done
  safe=$(failsafe)
  kill -KILL "$serve" && killed=$((killed + 1))
  wait "$serve" 2>/dev/null
  i=0  # erm alone: until its failsafe's command is on the bus (30 s at most)
  until [ "$(failsafe)" -gt "$safe" ] || [ $i -ge 300 ]; do sleep 0.1; i=$((i + 1)); done
done
echo "$killed" >"$out/killed"
kill -TERM "$ecu"
wait "$ecu"
echo "$?" >"$out/kill.status"
kill "$dump"
