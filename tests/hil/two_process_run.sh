#!/bin/sh
# The runs of tests/hil/two_process.sh, on a host or VM with a vcan (POSIX sh: the HIL VM has
# busybox, no bash and no python; the checks run on the host). Writes into OUT:
#   inprocN.{log,csv,json}  erm-sim ecu, scenario N in one process (the reference)
#   ecuN.{log,json,err}     erm-ecu --lockstep on IFACE      } scenario N as two processes
#   serveN.{json,err}       erm-sim serve on IFACE            }
#   candumpN.log            the bus as candump -L recorded it }
#   rt.{json,err}, rt_serve.json   200 real-time ticks of scenario 1
# usage: two_process_run.sh BIN_DIR IFACE OUT N=ULE...   (run from the repository's root)
set -u
bin="$1" iface="$2" out="$3"
shift 3
mkdir -p "$out"

listening() {  # listening ERR_FILE: until erm-ecu says it listens on the bus (120 s at most)
  i=0
  while [ $i -lt 1200 ]; do
    grep -q "listening on" "$1" 2>/dev/null && return 0
    sleep 0.1
    i=$((i + 1))
  done
  echo "two_process_run: erm-ecu never listened: $(cat "$1")" >&2
  return 1
}

two_processes() {  # two_processes NAME ECU_ARGS... -- SERVE_ARGS...: erm-ecu first, then erm-sim serve
  name="$1"
  shift
  ecu_args=""
  while [ "$1" != "--" ]; do ecu_args="$ecu_args $1"; shift; done
  shift
  # shellcheck disable=SC2086 # word splitting of the collected arguments is intended
  "$bin/erm-ecu" --camera-wait 300 $ecu_args --can "$iface" --json >"$out/$name.json" 2>"$out/$name.err" &
  ecu=$!
  listening "$out/$name.err" || { kill "$ecu"; return 1; }
  "$bin/erm-sim" serve --can "$iface" "$@"
  echo "$?" >"$out/${name}_serve.status"
  wait "$ecu"
  echo "$?" >"$out/$name.status"
}

status=0
for pair in "$@"; do
  s="${pair%%=*}" ule="${pair#*=}"
  "$bin/erm-sim" ecu --scenario "$s" --log "$out/inproc$s.log" --telemetry "$out/inproc$s.csv" --json >"$out/inproc$s.json" || status=1
  candump -L "$iface" >"$out/candump$s.log" &
  dump=$!
  two_processes "ecu$s" --set "detector.ule=$ule" --camera "shm:erm-hil-$s" --lockstep --log "$out/ecu$s.log" -- \
    --camera "shm:erm-hil-$s" --scenario "$s" --json >"$out/serve$s.json" 2>"$out/serve$s.err" || status=1
  kill "$dump"
done
# Real time: the vehicle runs 200 ticks; erm-ecu runs until it is told to stop.
ule="${1#*=}"
"$bin/erm-ecu" --camera-wait 300 --set "detector.ule=$ule" --can "$iface" --camera shm:erm-hil-rt --json >"$out/rt.json" 2>"$out/rt.err" &
ecu=$!
listening "$out/rt.err" || status=1
"$bin/erm-sim" serve --can "$iface" --camera shm:erm-hil-rt --scenario 1 --realtime --ticks 200 --json \
  >"$out/rt_serve.json" 2>"$out/rt_serve.err"
echo "$?" >"$out/rt_serve.status"
kill -TERM "$ecu"
wait "$ecu"
echo "$?" >"$out/rt.status"
exit $status
