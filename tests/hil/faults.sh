#!/usr/bin/env bash
# Faults on a real vcan, can-utils as the outside peer (issue 20's cases 3, 5 and 6; the runs are
# faults_run.sh, here natively where ERM_VCAN_IFACE names a vcan, else in the HIL VM):
#   bus-off: an error frame CAN_ERR_BUSOFF puts erm-ecu's port in bus-off and the supervisor in
#     the failsafe; no actuator frame leaves while bus-off; after CAN_ERR_RESTARTED the first
#     commands are the failsafe's and monitoring returns (failsafe.recovery_ticks healthy ticks);
#   injected frames: each refused frame is counted by its kind (CRC, length, repeated and jumping
#     alive counter, erm's own IDs from another sender); an extended ID and an FD frame never
#     reach the node (kernel filter, classic socket);
#   flood: cangen at full rate on PolicyCommand's ID: erm-ecu keeps ticking, reads at most 32
#     frames a tick, sends every actuator command, and ends cleanly.
# usage: faults.sh BIN_DIR REPO
set -u
bin="$1"
repo="$2"
source "$repo/tests/cli/checks.sh"
source "$repo/tests/hil/hil_lib.sh"
cd "$repo" || exit 1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# PolicyCommand frames for cansend, sealed by erm.dbc's rule (CRC-8 SAE J1850 over the ID's low
# and high byte, then bytes 0..6), computed here independently of the codec.
frames=$(python3 - <<'PY'
def crc8(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF
def policy(counter, corrupt=False, length=8):
    payload = [0x99, 0x99, 0x00, 0x80, 0, 0, counter % 16]  # a1 0.6, a2 0.5
    crc = crc8([0x10, 0x01] + payload)
    data = payload + [crc ^ (0x01 if corrupt else 0)]
    return "110#" + "".join("%02X" % b for b in data[:length])
x = 3
print(" ".join([
    policy(x), policy(x + 8),             # whatever came before, the reference is now x + 8
    policy(x + 9), policy(x + 9),         # in sequence, then the same counter again: repeated
    policy(x + 15), policy(x + 16),       # a jump of 6: out of sequence (re-synchronised), then in sequence
    policy(x + 17, corrupt=True),         # a bad CRC
    policy(x + 17, length=7),             # 7 bytes
    "120#0000008002000029", "140#2500008002000036",  # erm's own IDs, from another sender
]))
PY
)
run_on_vcan faults faults_run.sh "$bin" "$work/out" "$(ule_at A)" $frames
out="$work/out"
status_of() { cat "$out/$1.status" 2>/dev/null; }

# Bus-off, read off candump's log: the error frames' times and erm's actuator frames around them.
busoff=$(python3 - "$out/busoff.log" <<'PY'
import sys
off = on = None
commands = []  # (time, state)
for line in open(sys.argv[1]):
    t, _, frame = line.split()
    t = float(t.strip("()"))
    can_id, data = frame.split("#", 1)
    if can_id == "20000040": off = t
    elif can_id == "20000100": on = t
    elif can_id == "120": commands.append((t, int(data[8:10], 16) & 0x03))
before = [s for t, s in commands if off is not None and t < off]
during = [s for t, s in commands if off is not None and on is not None and off + 0.2 < t < on]
after = [s for t, s in commands if on is not None and t > on]
print(f"{off is not None and on is not None} {before[-1] if before else None} {len(during)} {after[0] if after else None} {0 in after}")
PY
)
read -r seen last_before during first_after recovered <<<"$busoff"
check "bus-off: both error frames on the bus" test "$seen" = True
check "bus-off: erm monitoring within 200 ticks of the vehicle's start" test "$(status_of busoff_monitoring)" = 0
check "bus-off: erm was monitoring before it" test "$last_before" = 0
check "bus-off: no actuator frame while bus-off" test "$during" = 0
check "bus-off: the first command after the restart is the failsafe's" test "$first_after" = 2
check "bus-off: monitoring returns after the restart" test "$recovered" = True
check "bus-off: the vehicle drove (serve exit 0)" test "$(status_of busoff_serve)" = 0
check "bus-off: erm-ecu ends cleanly" test "$(status_of busoff)" = 0
check "bus-off: its sends were refused, and counted" test "$(json_field "$out/busoff.json" actuator_send_failed)" != 0
check "bus-off: the port is error-active at the end" test "$(json_field "$out/busoff.json" bus_state)" = '"error_active"'

check "bus-off: the first error frame put the port in bus-off (reads reported it)" test "$(json_field "$out/busoff.json" bus_faults)" != 0

# Injected frames, counted by kind (plus what the first frame met: see the frames above).
check "injected: the vehicle drove first (serve exit 0)" test "$(status_of inject_serve)" = 0
check "injected: erm-ecu ends cleanly" test "$(status_of inject)" = 0
j="$out/inject.json"
check "injected: one bad CRC" test "$(json_field "$j" rejected_by_reason.crc_mismatch)" = 1
check "injected: one short frame" test "$(json_field "$j" rejected_by_reason.wrong_length)" = 1
check "injected: nothing else refused by format" test "$(json_field "$j" rejected_format)" = 2
repeated=$(json_field "$j" counter_repeated) jumped=$(json_field "$j" counter_out_of_sequence)
check "injected: the repeated counter (1, or 2 if the first frame repeated the vehicle's)" bash -c "[ $repeated -ge 1 ] && [ $repeated -le 2 ]"
check "injected: the two jumps (2, or 3 if the first frame jumped)" bash -c "[ $jumped -ge 2 ] && [ $jumped -le 3 ]"
check "injected: the first frame counted once" bash -c "[ $((repeated + jumped)) -ge 3 ] && [ $((repeated + jumped)) -le 4 ]"
check "injected: erm's own two IDs from another sender" test "$(json_field "$j" id_conflicts)" = 2
check "injected: the extended ID never reached the node" test "$(json_field "$j" foreign_frames)" = 0
check "injected: the FD frame was sent" test "$(status_of fd_sent)" = 0
check "injected: the FD frame never reached the node" test "$(json_field "$j" rejected_by_reason.not_classic)" = 0

# Flood.
f="$out/flood.json"
ticks=$(json_field "$f" ticks)
check "flood: cangen ran" test "$(status_of cangen)" = 0
check "flood: erm-ecu ends cleanly" test "$(status_of flood)" = 0
check "flood: an actuator command every tick" test "$(json_field "$f" actuator_sent)" = "$ticks"
check "flood: no actuator send failed" test "$(json_field "$f" actuator_send_failed)" = 0
read_frames=$(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(j["policy_accepted"]+j["status_accepted"]+j["trigger_accepted"]+j["rejected_format"]+j["rejected_counter"]+j["foreign_frames"]+j["id_conflicts"])' "$f")
check "flood: at most 32 frames read a tick ($read_frames in $ticks ticks)" test "$read_frames" -le $((32 * ticks))
check "flood: the random frames were refused" test "$(json_field "$f" rejected_format)" -gt 0
echo "flood: erm-ecu $ticks ticks, $read_frames frames read, $(json_field "$f" rejected_format) refused by format," \
  "$(json_field "$f" rx_overruns) dropped by the kernel (receive queue full), deadline misses $(json_field "$f" deadline_misses)"
[ -n "${ERM_HIL_KEEP:-}" ] && cp -r "$out" "$ERM_HIL_KEEP"
finish
