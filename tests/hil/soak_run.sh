#!/bin/sh
# The run of tests/hil/soak.sh on a vcan (POSIX sh for the HIL VM; the checks run on the host).
# One erm-ecu in real time for TICKS ticks; beside it erm-sim serve drives one episode after
# another, each with the fault the host drew for it (EPISODE = KIND:SCENARIO:SEED:DELAY_S):
#   silence   serve --policy-silence 40:8 (no PolicyCommand on 8 ticks of every 40)
#   freeze    serve --camera-freeze 40:6 (no camera frame on 6 ticks of every 40)
#   busoff    CAN_ERR_BUSOFF DELAY_S into the episode, CAN_ERR_RESTARTED 1 s later
#   badframes DELAY_S in, 3 PolicyCommands with a bad CRC and 2 of 7 bytes (counted in OUT/sent_*)
#   kill      serve killed with SIGKILL DELAY_S in (the camera writer dies; the next one reclaims it)
#   none      the episode as it is
# Each episode starts with a marker frame 7F0#KK (KK its index; erm's filter never takes it).
# candump's record (error frames too) into OUT/soak.log, erm-ecu's summary OUT/soak.json, its
# resident set at each episode's start into OUT/rss.txt (index, VmRSS kB).
# usage: soak_run.sh BIN_DIR IFACE OUT ULE TICKS EPISODE...   (run from the repository's root)
set -u
bin="$1" iface="$2" out="$3" ule="$4" ticks="$5"
shift 5
mkdir -p "$out"
log="$out/soak.log"
candump -L "$iface,#FFFFFFFF" >"$log" &
dump=$!
# Memory locked, as on a vehicle: every page resident from start-up (without, the first response
# faults its buffers in -- an RSS step and page faults on the tick path when it matters most).
"$bin/erm-ecu" --camera-wait 300 --set "detector.ule=$ule,rt.lock_memory=true,rt.prefault_stack_kib=256" --can "$iface" \
  --camera shm:erm-soak --ticks "$ticks" \
  --json >"$out/soak.json" 2>"$out/soak.err" &
ecu=$!
i=0
until grep -q "listening on" "$out/soak.err" 2>/dev/null || [ $i -ge 1200 ]; do sleep 0.1; i=$((i + 1)); done  # 120 s at most

crc=0 short=0 k=0
: >"$out/rss.txt"
: >"$out/episodes.txt"
for episode in "$@"; do
  kill -0 "$ecu" 2>/dev/null || break  # erm-ecu has done its ticks
  IFS=: read -r kind scenario seed delay <<EOF
$episode
EOF
  k=$((k + 1))
  echo "$k $(awk '/^VmRSS:/ { print $2 }' "/proc/$ecu/status")" >>"$out/rss.txt"
  echo "$k $(grep -E '^(VmRSS|RssAnon|RssFile|RssShmem|VmData|VmStk|VmLck):' "/proc/$ecu/status" | tr -s ' \t\n' ' ')" >>"$out/memory.txt"
  cansend "$iface" "7F0#$(printf '%02X' $((k % 256)))"
  faults=""
  [ "$kind" = silence ] && faults="--policy-silence 40:8"
  [ "$kind" = freeze ] && faults="--camera-freeze 40:6"
  # shellcheck disable=SC2086 # $faults: two words or none
  "$bin/erm-sim" serve --can "$iface" --camera shm:erm-soak --scenario "$scenario" --seed "$seed" --realtime --ticks 300 \
    $faults --json >"$out/serve$k.json" 2>"$out/serve$k.err" &
  serve=$!
  case "$kind" in
    busoff)
      sleep "$delay"
      cansend "$iface" 20000040#0000000000000000 # CAN_ERR_FLAG | CAN_ERR_BUSOFF
      sleep 1
      cansend "$iface" 20000100#0000000000000000 ;; # CAN_ERR_FLAG | CAN_ERR_RESTARTED
    badframes)
      sleep "$delay"
      for frame in 110#9999008000000000 110#99990080000000 110#9999008000000AFF 110#99990080000000 110#99990080000001FF; do
        cansend "$iface" "$frame" && case ${#frame} in 20) crc=$((crc + 1)) ;; *) short=$((short + 1)) ;; esac
        sleep 0.1
      done ;;
    kill)
      sleep "$delay"
      kill -KILL "$serve" ;;
  esac
  wait "$serve"
  echo "$k $kind $scenario $seed $delay $?" >>"$out/episodes.txt"
done
echo "$crc" >"$out/sent_crc"
echo "$short" >"$out/sent_short"
echo "$k" >"$out/episodes_run"
i=0  # erm-ecu ends at its TICKS; it was given enough episodes for them (60 s more at most)
while kill -0 "$ecu" 2>/dev/null && [ $i -lt 600 ]; do sleep 0.1; i=$((i + 1)); done
kill -TERM "$ecu" 2>/dev/null
wait "$ecu"
echo "$?" >"$out/soak.status"
kill "$dump"
