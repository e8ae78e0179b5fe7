#!/usr/bin/env bash
# erm-sim end to end: the contact sheet is written, frames of a scenario and of a bare pose are
# rendered, a run without a response collides (the paper's worst case), runs are reproducible,
# bad input gives one line and a non-zero exit, and the robustness suite differs from the
# paper's only in its lighting (drawn per run there, one fixed light here: METHOD.md D3).
# usage: test_erm_sim.sh BIN_DIR SCENARIO_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
bin="$1/erm-sim"
scenarios="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

check "contact sheet" "$bin" contact-sheet --scenarios "$scenarios" --out "$work/sheet.png"
check "contact sheet is a PNG" bash -c "head -c 8 '$work/sheet.png' | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a'"
check "render" "$bin" render --scenario "$scenarios/scenario_4.json" --distance 20 --scale 2 --out "$work/s4.png"
# A bare pose on the nominal town: location A's forward lane (straight 0, heading east).
check "render a pose" "$bin" render --pose 100,-1.75,0 --seed 3 --scale 2 --out "$work/pose.png"
check "render a pose: a PNG" bash -c "head -c 8 '$work/pose.png' | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a'"
"$bin" render --pose 100,-1.75,0 --seed 3 --scale 2 --out "$work/pose_again.png" >/dev/null
check "render a pose repeats for a seed" cmp -s "$work/pose.png" "$work/pose_again.png"
err=$("$bin" render --pose 100,north,0 --out "$work/bad.png" 2>&1 >/dev/null); status=$?
check "bad pose: exit 2" test "$status" -eq 2
check "bad pose: one line naming the option and the value" one_line_naming "$err" --pose 100,north,0
err=$("$bin" render --out "$work/bad.png" 2>&1 >/dev/null); status=$?
check "render without a scenario or pose: exit 2" test "$status" -eq 2
for id in 1 6; do
  out=$("$bin" scenario --file "$scenarios/scenario_$id.json" --responder none --json)
  check "scenario $id without a response collides" grep -q '"with": "obstacle"' <<<"$out"
done
a=$("$bin" scenario --file "$scenarios/scenario_2.json" --responder random --seed 5 --json)
b=$("$bin" scenario --file "$scenarios/scenario_2.json" --responder random --seed 5 --json)
check "random runs repeat for a seed" test "$a" = "$b"
printf '{"format": "erm-scenario/1", "id": 1}\n' > "$work/bad.json"
err=$("$bin" scenario --file "$work/bad.json" 2>&1 >/dev/null); status=$?
check "bad scenario: exit 1" test "$status" -eq 1
check "bad scenario: one line naming the file" bash -c "[ \$(wc -l <<<'$err') -eq 1 ] && grep -q 'bad.json' <<<'$err'"
err=$("$bin" scenario --file "$scenarios/scenario_1.json" --responder bo 2>&1 >/dev/null); status=$?
check "unknown responder: exit 2" test "$status" -eq 2
check "dataset" "$bin" dataset --frames 40 --seed 2 --out "$work/nominal.ermds"
check "dataset size: header + 40 records" test "$(stat -c %s "$work/nominal.ermds")" -eq $((48 + 40 * 12304))
"$bin" dataset --frames 40 --seed 2 --out "$work/again.ermds" 2>/dev/null >/dev/null
check "dataset repeats for a seed" cmp -s "$work/nominal.ermds" "$work/again.ermds"
"$bin" dataset --frames 40 --seed 3 --out "$work/other.ermds" 2>/dev/null >/dev/null
check "another seed, other routes, lighting and noise" bash -c "! cmp -s '$work/nominal.ermds' '$work/other.ermds'"
# Perturbed starts: zero offsets are the plain dataset, byte for byte (old files stay
# reproducible); turned starts change the views; out-of-range offsets are refused by name.
"$bin" dataset --frames 40 --seed 2 --heading-offset-deg 0 --lateral-offset-m 0 --out "$work/zero.ermds" 2>/dev/null >/dev/null
check "zero offsets: the plain dataset" cmp -s "$work/nominal.ermds" "$work/zero.ermds"
check "perturbed dataset" "$bin" dataset --frames 40 --seed 2 --drive-s 1 --heading-offset-deg 30 \
  --lateral-offset-m 1.5 --perturbed-share 1 --out "$work/turned.ermds"
"$bin" dataset --frames 40 --seed 2 --drive-s 1 --out "$work/straight.ermds" 2>/dev/null >/dev/null
check "perturbed starts change the frames" bash -c "! cmp -s '$work/straight.ermds' '$work/turned.ermds'"
err=$("$bin" dataset --frames 40 --heading-offset-deg 95 --out "$work/x.ermds" 2>&1 >/dev/null); status=$?
check "heading offset out of range: exit 2, named" bash -c "[ $status -eq 2 ] && grep -q -- '--heading-offset-deg' <<<'$err'"
err=$("$bin" dataset --frames 40 --perturbed-share 1.5 --out "$work/x.ermds" 2>&1 >/dev/null); status=$?
check "perturbed share out of range: exit 2, named" bash -c "[ $status -eq 2 ] && grep -q -- '--perturbed-share' <<<'$err'"
check "plot" "$bin" plot --file "$scenarios/scenario_6.json" --responder random --seed 4 --out "$work/plot.png"
check "plot is a PNG" bash -c "head -c 8 '$work/plot.png' | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a'"
# The robustness suite: the same scenarios with the four lighting ranges drawn per run, and each
# file still loads.
for file in "$scenarios"/scenario_*.json; do
  name=$(basename "$file")
  check "$name: the robustness suite's differs only in the four lighting lines" \
    test "$(diff "$file" "$scenarios/robustness/$name" | grep -c '^>')" -eq 4
done
check "a robustness scenario loads and renders" "$bin" render --scenario "$scenarios/robustness/scenario_9.json" --out "$work/drawn9.png"
check "help" "$bin" --help

# Bad input and faults (issue 18).
# The contact sheet's labels stay within their tiles, however long the obstacle's type: the gap
# between the first two tiles stays background through the label band.
mkdir -p "$work/long"
python3 - "$scenarios/scenario_1.json" "$work/long/scenario_1.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["obstacle"]["type"] = "an_extremely_long_obstacle_type_for_one_tile"
json.dump(s, open(sys.argv[2], "w"))
PY
cp "$scenarios/scenario_2.json" "$work/long/"
"$bin" contact-sheet --scenarios "$work/long" --scale 2 --out "$work/long_sheet.png" >/dev/null 2>&1
check "contact sheet: a long label stays within its tile" python3 - "$work/long_sheet.png" <<'PY'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
pos, idat = 8, b""
while pos < len(data):
    n, kind = struct.unpack(">I", data[pos:pos + 4])[0], data[pos + 4:pos + 8]
    body = data[pos + 8:pos + 8 + n]
    pos += 12 + n
    if kind == b"IHDR": w, h = struct.unpack(">II", body[:8])
    if kind == b"IDAT": idat += body
raw, stride, rows, prev, i = zlib.decompress(idat), 3 * w, [], bytearray(3 * w), 0
for y in range(h):  # undo the PNG row filters
    f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
    i += 1 + stride
    for x in range(stride):
        a, b, c = (line[x - 3] if x >= 3 else 0), prev[x], (prev[x - 3] if x >= 3 else 0)
        p = a + b - c
        pr = a if abs(p - a) <= abs(p - b) and abs(p - a) <= abs(p - c) else (b if abs(p - b) <= abs(p - c) else c)
        line[x] = (line[x] + [0, a, b, (a + b) // 2, pr][f]) & 255
    rows.append(line)
    prev = line
tile, margin, label = 64 * 2, 8, 24  # contact_sheet_command.cpp's layout at --scale 2
gap = range(margin + tile, 2 * margin + tile)
bad = [(x, y) for y in range(margin, margin + label) for x in gap if tuple(rows[y][3 * x:3 * x + 3]) != (32, 32, 32)]
sys.exit(1 if bad else 0)
PY
if full_device "$work/full"; then
  err=$("$bin" render --scenario "$scenarios/scenario_1.json" --out "$work/full" 2>&1 >/dev/null); status=$?
  check "PNG on a full disk: exit 1" test "$status" -eq 1
  check "PNG on a full disk: one line naming it" one_line_naming "$err" "$work/full" "write failed"
  check "PNG on a full disk: the device node is not removed" test -c "$work/full"
fi
err=$("$bin" render --scenario "$scenarios/scenario_1.json" --out "$work/no/such/dir/x.png" 2>&1 >/dev/null)
check "PNG into a missing directory: one line naming it" one_line_naming "$err" "no/such/dir/x.png" "cannot write"
mkdir -p "$work/adir"
err=$("$bin" scenario --file "$work/adir" 2>&1 >/dev/null); status=$?
check "scenario is a directory: exit 1, named" one_line_naming "$err" "$work/adir" "is a directory"
err=$( (ulimit -v 2000000; timeout 20 "$bin" scenario --file /dev/zero) 2>&1 >/dev/null)
check "scenario /dev/zero: refused at once" one_line_naming "$err" /dev/zero "not a regular file"
truncate -s 20000000 "$work/huge.json"
err=$("$bin" scenario --file "$work/huge.json" 2>&1 >/dev/null)
check "scenario over the size cap: refused by name" one_line_naming "$err" huge.json "over the limit"

finish
