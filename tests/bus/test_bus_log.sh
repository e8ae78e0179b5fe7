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
# Everything the checker prints, a traceback included, but canmatrix's notes on formats it lacks.
checker() { /usr/bin/python3 "$repo/tests/bus/check_candump.py" "$@" 2>&1 | grep -v ' is not supported$'; }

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
# Tick 40's ActuatorCommand with its a1 low byte changed, and its CRC made right again: only the
# signal comparison can find it.
/usr/bin/python3 - "$log" "$work/changed.log" <<'PY'
import sys
def crc8(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF
n, out = 0, []
for line in open(sys.argv[1]):
    t, iface, frame = line.split()
    can_id, data = frame.split("#")
    if can_id == "120":
        if n == 40:
            b = bytearray.fromhex(data)
            b[0] ^= 0x01
            b[7] = crc8([0x20, 0x01] + list(b[:7]))
            frame = can_id + "#" + b.hex().upper()
        n += 1
    out.append(f"{t} {iface} {frame}\n")
open(sys.argv[2], "w").writelines(out)
PY
check "control: the changed log differs" bash -c "! cmp -s $log $work/changed.log"
out=$(decode --log "$work/changed.log" --telemetry "$csv" --lockstep --times)
check "control: a changed a1 is found at tick 40" one_line_naming "$out" "tick 40" "ActuatorCommand.A1"
# The same byte changed without the CRC made right: the frame's seal finds it first.
awk 'BEGIN { n = 0 } / 120#/ { if (n++ == 40) { split($3, p, "#"); b = substr(p[2], 1, 2); c = (b == "00") ? "01" : "00"; $3 = p[1] "#" c substr(p[2], 3) } } { print }' "$log" >"$work/unsealed.log"
out=$(decode --log "$work/unsealed.log" --telemetry "$csv" --lockstep --times)
check "control: a changed byte breaks the frame's CRC, named by line" one_line_naming "$out" "unsealed.log:" "does not seal"
# A line missing its last hex digit, and a line of garbage: named by line, never a traceback.
awk 'NR == 7 { print substr($0, 1, length($0) - 1); next } { print }' "$log" >"$work/cut.log"
out=$(checker --dbc runtime/codec/erm.dbc --log "$work/cut.log" --telemetry "$csv")
check "control: a cut line is named (file and line)" one_line_naming "$out" "cut.log:7" "not a candump -L line"
check "control: a cut line is no traceback" lacks "$out" "Traceback"
{ head -n 3 "$log"; echo "garbage"; tail -n +4 "$log"; } >"$work/garbage.log"
out=$(checker --dbc runtime/codec/erm.dbc --log "$work/garbage.log" --telemetry "$csv")
check "control: a garbage line is named" one_line_naming "$out" "garbage.log:4"
out=$(checker --dbc runtime/codec/erm.dbc --log "$work/none.log" --telemetry "$csv")
check "control: a missing log is one line, no traceback" bash -c "[ \"\$(wc -l <<<'$out')\" -eq 1 ] && ! grep -q Traceback <<<'$out'"
# A DBC whose Crc is 4 bits: it no longer describes the bus.
sed 's/SG_ Crc : 56|8@1+/SG_ Crc : 56|4@1+/' runtime/codec/erm.dbc >"$work/crc4.dbc"
out=$(checker --dbc "$work/crc4.dbc" --log "$log" --telemetry "$csv")
check "control: a DBC with a 4-bit Crc is refused" one_line_naming "$out" "crc4.dbc" "Crc: expected 56|8"
grep -v -m1 -n ' 140#' "$log" >/dev/null
awk '/ 140#/ && !done { done = 1; next } { print }' "$log" >"$work/lost.log"
out=$(decode --log "$work/lost.log" --telemetry "$csv" --lockstep --times)
check "control: a lost ErmStatus is found" one_line_naming "$out" "ErmStatus frames" "ticks in"
finish
