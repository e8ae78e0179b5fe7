#!/usr/bin/env bash
# erm-ecu, the firmware binary: its own command line (no host CLI library), its configuration
# validated with one-line errors, the whole start-up (configuration, int8 model, responder,
# supervisor) by --check, and no host or simulator code inside it.
# usage: test_erm_ecu.sh BIN_DIR SOURCE_DIR   (run from anywhere; paths are resolved here)
set -u
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
bin="$1/erm-ecu"
cd "$2" || exit 1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
conf=runtime/ecu/erm-ecu.conf

check "help: exit 0" bash -c "\"$bin\" --help >/dev/null"
check "help: names --check" bash -c "\"$bin\" --help | grep -q -- --check"
table=$("$bin" --config "$conf" --print-config)
for name in model.path detector.ule detector.arm_when_steady failsafe.vehicle_timeout_ms response.responder loop.period_ms; do
  check "print-config lists $name" grep -qF "$name = " <<<"$table"
done

out=$("$bin" --config "$conf" --set detector.ule=30 --check 2>/dev/null); status=$?
check "check: start-up complete (exit 0)" test "$status" -eq 0
check "check: reports the int8 model and the responder" one_line_naming "$out" "start-up complete" vae.ermq "responder bo"
json=$("$bin" --config "$conf" --set detector.ule=30 --check --json 2>/dev/null); status=$?
check "check --json: exit 0" test "$status" -eq 0
# The heap each start-up step took: the model's is at least its int8 weights (the blob's size),
# and the steps together are no more than the heap in use after start-up.
check "check --json: the heap by owner, within the heap in use" python3 -c '
import json, os, sys
d = json.loads(sys.argv[1])
parts = [d[k] for k in ("heap_model_bytes", "heap_responder_bytes", "heap_ports_bytes", "heap_node_bytes")]
assert d["startup"] == "complete" and all(p > 0 for p in parts), d
assert d["heap_model_bytes"] >= os.path.getsize("runtime/models/vae.ermq") // 2, d
assert sum(parts) <= d["heap_in_use_bytes"] and d["sizeof_ecu_bytes"] <= d["heap_node_bytes"], d' "$json"
# The detector: the product's by default (the file and the built-in defaults agree), the paper's
# selectable, and the options beyond the paper validated with one-line errors.
for conf_or_not in "--config $conf" ""; do
  table=$("$bin" $conf_or_not --print-config)
  for row in "detector.signal = corridor" "detector.rule = persistence" "detector.persist_count = 3" "detector.persist_window = 3" "detector.median = 1"; do
    check "the product's detector${conf_or_not:+ (erm-ecu.conf)}: $row" grep -qF "$row" <<<"$table"
  done
done
out=$("$bin" --set detector.ule=30,detector.signal=whole_frame,detector.rule=extrapolate --check 2>/dev/null); status=$?
check "the paper's detector: start-up complete" test "$status" -eq 0
err=$("$bin" --set detector.ule=3,detector.median=4 --check 2>&1 >/dev/null)
check "an even median: one line naming detector.median" one_line_naming "$err" detector.median "odd"
err=$("$bin" --set detector.ule=3,detector.persist_count=4 --check 2>&1 >/dev/null)
check "k above n: one line naming detector.persist_count" one_line_naming "$err" detector.persist_count "detector.persist_window"
err=$("$bin" --set detector.ule=3,detector.persist_window=20 --check 2>&1 >/dev/null)
check "n above M: one line naming detector.persist_window" one_line_naming "$err" detector.persist_window "detector.window"
err=$("$bin" --set detector.ule=3,detector.signal=lane --check 2>&1 >/dev/null)
check "an unknown signal: one line naming the choices" one_line_naming "$err" detector.signal "corridor|whole_frame"
err=$("$bin" --set detector.ule=3,corridor.half_width=0 --check 2>&1 >/dev/null)
check "a corridor of no width: one line naming corridor.half_width" one_line_naming "$err" corridor.half_width "[0.1, 10]"

err=$("$bin" --config "$conf" --check 2>&1 >/dev/null); status=$?
check "check without a ULe: exit 1" test "$status" -eq 1
check "check without a ULe: one line naming detector.ule" one_line_naming "$err" detector.ule "not set"
err=$("$bin" --set detector.ule=30,model.path=runtime/models/vae.safetensors --check 2>&1 >/dev/null); status=$?
check "float model: refused by the firmware (exit 1)" test "$status" -eq 1
check "float model: one line naming the file and the int8 VAE" one_line_naming "$err" vae.safetensors ".ermq"
err=$("$bin" --set detector.ule=30,model.path="$work/none.ermq" --check 2>&1 >/dev/null); status=$?
check "missing model: one line naming it" one_line_naming "$err" none.ermq "cannot open"
err=$("$bin" --set detector.ule=30 2>&1 >/dev/null); status=$?
check "no ports: exit 2" test "$status" -eq 2
check "no ports: one line naming --can and --camera" one_line_naming "$err" --can --camera
err=$("$bin" --set detector.ule=30 --can vcan0 --camera erm-camera 2>&1 >/dev/null); status=$?
check "camera without shm: exit 2, one line" bash -c "[ $status -eq 2 ] && [ \"$(wc -l <<<"$err")\" -eq 1 ]"
check "camera without shm: names the value" one_line_naming "$err" "shm:NAME" erm-camera
err=$("$bin" --set detector.ule=30 --ticks x 2>&1 >/dev/null); status=$?
check "--ticks x: exit 2, one line naming it" bash -c "[ $status -eq 2 ] && grep -qF -- '--ticks' <<<'$err'"
# On a kernel without CAN (these machines) or with no such interface: one line naming it.
err=$(timeout 20 "$bin" --set detector.ule=30 --can ermnone0 --camera shm:erm-test-none 2>&1 >/dev/null); status=$?
check "no such CAN interface: exit 1" test "$status" -eq 1
check "no such CAN interface: one line naming it" one_line_naming "$err" "socketcan 'ermnone0'"

err=$("$bin" --bogus 2>&1 >/dev/null); status=$?
check "unknown option: exit 2" test "$status" -eq 2
check "unknown option: one line naming it" one_line_naming "$err" --bogus
err=$("$bin" --config 2>&1 >/dev/null); status=$?
check "missing value: exit 2" test "$status" -eq 2
printf 'detector.window = 15\nresponse.length_scale = 0\n' >"$work/bad.conf"
err=$("$bin" --config "$work/bad.conf" --check 2>&1 >/dev/null); status=$?
check "bad value: exit 1" test "$status" -eq 1
check "bad value: one line naming file:line, parameter, value" one_line_naming "$err" "bad.conf:2" response.length_scale "'0'"
err=$("$bin" --set detector.window=15,detector.window=16 2>&1 >/dev/null)
check "--set twice: one line" one_line_naming "$err" --set detector.window twice
mkdir -p "$work/adir"
err=$("$bin" --config "$work/adir" 2>&1 >/dev/null)
check "config is a directory: one line naming it" one_line_naming "$err" "$work/adir" "is a directory"
err=$( (ulimit -v 2000000; timeout 20 "$bin" --config /dev/zero) 2>&1 >/dev/null)
check "config /dev/zero: refused at once" one_line_naming "$err" /dev/zero "not a regular file"
printf '\xef\xbb\xbfdetector.window = 15\n' >"$work/bom.conf"
check "config with a byte-order mark: read" bash -c "\"$bin\" --config '$work/bom.conf' --print-config | grep -qF 'detector.window = 15'"

# Issue 29: repeated --set and --config merge in order; a name twice among them is refused.
out=$("$bin" --set detector.ule=30 --set detector.window=10 --check 2>&1); status=$?
check "two --set lists: both applied (exit 0)" test "$status" -eq 0
check "two --set lists: the first's ULe kept" grep -qF "ULe 30" <<<"$out"
check "two --set lists: the second's window kept" bash -c "\"$bin\" --set detector.ule=30 --set detector.window=10 --print-config | grep -qF 'detector.window = 10'"
err=$("$bin" --set detector.ule=30 --set detector.ule=31 --check 2>&1 >/dev/null); status=$?
check "a name in two --set lists: exit 1" test "$status" -eq 1
check "a name in two --set lists: one line naming it" one_line_naming "$err" --set detector.ule twice
printf 'detector.window = 12\n' >"$work/a.conf"
printf 'detector.horizon = 6\n' >"$work/b.conf"
table=$("$bin" --config "$work/a.conf" --config "$work/b.conf" --print-config)
check "two --config files merge: the first's" grep -qF "detector.window = 12" <<<"$table"
check "two --config files merge: the second's" grep -qF "detector.horizon = 6" <<<"$table"
err=$("$bin" --config "$work/a.conf" --config "$work/a.conf" --print-config 2>&1 >/dev/null)
check "a name in two --config files: one line naming it" one_line_naming "$err" a.conf detector.window twice
# Every argument checked before anything is opened: at once, without touching CAN.
for camera in "shm:a/b" "shm:" "shm:$(head -c 300 /dev/zero | tr '\0' n)"; do
  err=$(timeout 5 "$bin" --set detector.ule=30 --can ermnone0 --camera "$camera" 2>&1 >/dev/null); status=$?
  check "camera '${camera:0:12}...': refused at once (exit 2)" test "$status" -eq 2
  check "camera '${camera:0:12}...': one line naming --camera, not the CAN port" bash -c "one_line() { [ \"\$(wc -l <<<\"\$1\")\" -eq 1 ]; }; one_line '$err' && grep -qF -- '--camera' <<<'$err' && ! grep -q socketcan <<<'$err'"
done
err=$(timeout 5 "$bin" --set detector.ule=30 --can ermnone0 --camera shm:erm-x --log /nonexistent-dir/x.log 2>&1 >/dev/null); status=$?
check "a log in no directory: refused before the CAN port (exit 1)" test "$status" -eq 1
check "a log in no directory: one line naming it" one_line_naming "$err" "--log '/nonexistent-dir/x.log'" "No such file"
err=$("$bin" --set detector.ule=30 --camera-wait 5000 --check 2>&1 >/dev/null); status=$?
check "--camera-wait beyond an hour: refused (exit 2) naming it" bash -c "[ $status -eq 2 ] && grep -qF -- '--camera-wait' <<<\"$err\""
for ticks in 99999999999999999999 -1 +5 " 5"; do
  err=$("$bin" --set detector.ule=30 --ticks "$ticks" --check 2>&1 >/dev/null); status=$?
  check "--ticks '$ticks': refused (exit 2)" test "$status" -eq 2
done

long_path=$(head -c 5000 /dev/zero | tr '\0' a).ermq
err=$("$bin" --set "detector.ule=30,model.path=$long_path" --check 2>&1 >/dev/null); status=$?
check "a 5,000-character model.path: exit 1" test "$status" -eq 1
check "a 5,000-character model.path: one short line naming it" bash -c "[ \$(wc -l <<<\"$err\") -eq 1 ] && [ \${#err} -lt 300 ] && grep -qF model.path <<<\"$err\""

# The binary holds no host or simulator code (the CMake check's effect, seen in the symbols).
symbols=$(nm -C "$bin" 2>/dev/null | grep -cE 'erm::(sim|cli|sim_tool|model_io::.*safetensors)::' || true)
check "no erm::sim / erm::cli symbols in the firmware" test "$symbols" -eq 0
check "the firmware is built from the node (positive control: erm::ecu symbols)" bash -c "nm -C \"$bin\" | grep -q 'erm::ecu::'"

finish
