#!/usr/bin/env bash
# The bus as an outside tool reads it: erm-sim ecu --log records the node's frames in candump's
# log format; check_candump.py decodes them with erm.dbc through python3-canmatrix and
# python3-can (Debian's) and compares every signal with the run's telemetry. Broken logs are
# the positive controls: the check must notice a changed byte and a lost frame.
# usage: test_bus_log.sh BIN_DIR REPO
set -u
bin="$1/erm-sim"
repo="$2"
source "$repo/tests/cli/checks.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$repo"
decode() { /usr/bin/python3 "$repo/tests/bus/check_candump.py" --dbc "$repo/runtime/codec/erm.dbc" "$@" 2>/dev/null; }

for run in "1 20" "6 20" "2 30"; do
  set -- $run
  log="$work/s$1_$2.log" csv="$work/s$1_$2.csv"
  check "scenario $1 at $2 km/h: runs" bash -c "\"$bin\" ecu --scenario $1 --speed $2 --log $log --telemetry $csv >/dev/null"
  check "scenario $1 at $2 km/h: every line is candump's format" \
    bash -c "! grep -vqE '^\([0-9]{10}\.[0-9]{6}\) loopback [0-9A-F]{3}#([0-9A-F]{2}){8}$' $log"
  out=$(decode --log "$log" --telemetry "$csv" --lockstep --times)
  check "scenario $1 at $2 km/h: canmatrix decodes the log to the telemetry" one_line_naming "$out" "match the telemetry"
done

# Positive controls on scenario 1's log.
log="$work/s1_20.log" csv="$work/s1_20.csv"
# Tick 40's ActuatorCommand with its a1 low byte changed (the CRC is not the outside check's business).
awk 'BEGIN { n = 0 } / 120#/ { if (n++ == 40) { split($3, p, "#"); b = substr(p[2], 1, 2); c = (b == "00") ? "01" : "00"; $3 = p[1] "#" c substr(p[2], 3) } } { print }' "$log" >"$work/changed.log"
check "control: the changed log differs" bash -c "! cmp -s $log $work/changed.log"
out=$(decode --log "$work/changed.log" --telemetry "$csv" --lockstep --times)
check "control: a changed a1 is found at tick 40" one_line_naming "$out" "tick 40" "ActuatorCommand.A1"
grep -v -m1 -n ' 140#' "$log" >/dev/null
awk '/ 140#/ && !done { done = 1; next } { print }' "$log" >"$work/lost.log"
out=$(decode --log "$work/lost.log" --telemetry "$csv" --lockstep --times)
check "control: a lost ErmStatus is found" one_line_naming "$out" "ErmStatus frames" "ticks in"
finish
