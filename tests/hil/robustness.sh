#!/usr/bin/env bash
# Issue 29's cases that need a CAN socket, on a real vcan (the runs are robustness_run.sh,
# natively where ERM_VCAN_IFACE names a vcan, else in the HIL VM; on this host they are reached
# only through the unit tests and a stand-in): erm-ecu and erm-sim serve refuse a bad camera name
# before the bus, a FIFO at once, an object anyone may write; a log on a full file system fails
# the run naming it and leaves the old log whole; a killed serve's channel is reclaimed and
# removed by the next.
# usage: robustness.sh BIN_DIR REPO
set -u
bin="$1"
repo="$2"
source "$repo/tests/cli/checks.sh"
source "$repo/tests/hil/hil_lib.sh"
cd "$repo" || exit 1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run_on_vcan robustness robustness_run.sh "$bin" "$work/out" "$(ule_at A)"
out="$work/out"
status_of() { cat "$out/$1.status" 2>/dev/null; }
err_of() { cat "$out/$1.err" 2>/dev/null; }
refused() {  # refused NAME STATUS WORD: exit STATUS with one line containing WORD (the last line of stderr)
  [ "$(status_of "$1")" = "$2" ] && one_line_naming "$(err_of "$1" | grep -v 'listening on')" "$3"
}

for tool in ecu serve; do
  check "$tool: shm:a/b refused before the bus (exit 2, one line)" refused "name_$tool" 2 "shm:a/b"
  check "$tool: nothing opened for shm:a/b" lacks "$(err_of "name_$tool")" "listening on"
  check "$tool: a FIFO at the camera's name refused at once (exit 1, one line)" refused "fifo_$tool" 1 "not a shared-memory object"
  check "$tool: an object anyone may write refused (exit 1, one line)" refused "mode_$tool" 1 "writable by its group or by anyone"
  check "$tool: a full log fails the run (exit 1), naming the log" refused "full_$tool" 1 "/tmp/small/$tool.log"
  check "$tool: the old log survives a failed one" test "$(cat "$out/full_${tool}_old.log" 2>/dev/null)" = "an old log"
done
dropped=$(json_field "$out/full_ecu.json" log_dropped)
check "ecu: the full log's run reports what it could not write (log_dropped $dropped)" bash -c "[ '$dropped' -gt 0 ] 2>/dev/null"
check "stale: the killed serve left its channel" grep -qx erm-stale "$out/stale_left"
check "stale: the next serve took it over and drove (exit 0)" test "$(status_of stale)" = 0
check "stale: ... and removed it at its end" bash -c "! grep -qx erm-stale '$out/stale_after'"
[ -n "${ERM_HIL_KEEP:-}" ] && cp -r "$out" "$ERM_HIL_KEEP"
finish
