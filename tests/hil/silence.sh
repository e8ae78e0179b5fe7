#!/usr/bin/env bash
# Silence on a real vcan (issue 20's cases 4 and 7; the runs are silence_run.sh, natively where
# ERM_VCAN_IFACE names a vcan, else in the HIL VM). From the bus as recorded:
#   lockstep (simulation time, exact): the policy ECU falls silent while erm monitors; erm's
#     command is the failsafe's -- full brake, wheels straight -- within 150 ms (3 periods) of the
#     last policy command, in 100 % of at least MIN_REPETITIONS; when the policy returns, erm
#     monitors again within failsafe.recovery_ticks (10) ticks (the documented rule);
#   killed (real time): the simulator -- policy ECU, camera writer, vehicle -- dies by SIGKILL
#     while erm monitors: erm reaches the failsafe's command each time and ends cleanly; a writer
#     killed mid-frame leaves no torn frame to use (the reader's seqlock and CRC; the unit test
#     kills one at a known point). The delays in milliseconds are reported, not asserted (a VM
#     under TCG ends some ticks late).
# usage: silence.sh BIN_DIR REPO [RUNS] [KILLS] [MIN_REPETITIONS]   (4 20 100 in make test; make
# hil-volume: 40 200 1000)
set -u
bin="$1"
repo="$2"
runs="${3:-4}"
kills="${4:-20}"
minimum="${5:-100}"
source "$repo/tests/cli/checks.sh"
source "$repo/tests/hil/hil_lib.sh"
cd "$repo" || exit 1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ule=$(ule_at C)  # scenario 4's place
# The VM's bound: 40 min as the suite runs it (4 runs, 20 kills), more for make hil-volume's counts.
timeout=$((300 + 120 * runs + 20 * kills))
HIL_VM_TIMEOUT=$((timeout > 2400 ? timeout : 2400)) run_on_vcan silence silence_run.sh "$bin" "$work/out" "$ule" "$runs" "$kills"
out="$work/out"
for s in $(seq "$runs"); do
  check "lockstep run $s: serve and erm-ecu exit 0" test "$(cat "$out/silence${s}_serve.status" "$out/silence$s.status" 2>/dev/null | tr -d '\n')" = 00
done

result=$(python3 - "$out" "$runs" <<'PY'
import statistics, sys
out, runs = sys.argv[1], int(sys.argv[2])
def read(path):  # the bus as (time, id, data)
    frames = []
    for line in open(path):
        t, _, frame = line.split()
        can_id, data = frame.split("#", 1)
        frames.append((float(t.strip("()")), can_id, data))
    return frames
state = lambda d: int(d[8:10], 16) & 3
safe = lambda d: state(d) == 2 and d[0:8] == "00000080"  # a1 0 (full brake), a2 0x8000 (straight)
def episodes(frames, gap):  # indices of the last PolicyCommand before a silence longer than gap
    policy = [i for i, (_, c, _) in enumerate(frames) if c == "110"]
    return [i for i, j in zip(policy, policy[1:] + [None]) if j is None or frames[j][0] - frames[i][0] > gap]
counted = passed = recovered = 0
lockstep_ms = {}  # delay to the failsafe's command -> repetitions
for run in range(1, runs + 1):
    frames = read(f"{out}/silence{run}.log")
    for i in episodes(frames, 0.051)[:-1]:  # the last one is the end of the run
        t0 = frames[i][0]
        before = [d for t, c, d in frames[:i + 1] if c == "120"]
        if not before or state(before[-1]) != 0:
            continue  # erm was not monitoring (start-up, or responding): not a repetition
        counted += 1
        first_safe = next((t for t, c, d in frames[i + 1:] if c == "120" and safe(d)), None)
        passed += first_safe is not None and first_safe - t0 <= 0.150 + 1e-6
        if first_safe is not None:
            ms = round((first_safe - t0) * 1000)
            lockstep_ms[ms] = lockstep_ms.get(ms, 0) + 1
        back = next((t for t, c, _ in frames[i + 1:] if c == "110"), None)
        mon = next((t for t, c, d in frames[i + 1:] if c == "120" and back is not None and t >= back and state(d) == 0), None)
        recovered += mon is not None and mon - back <= 10 * 0.050 + 1e-6
frames = read(f"{out}/kill.log")
kills = episodes(frames, 0.3)
delays = []
for i in kills:
    t0 = frames[i][0]
    after = [(t, d) for t, c, d in frames[i + 1:] if c == "120" and t - t0 < 0.5]
    s = next((t for t, d in after if safe(d)), None)
    if s is not None:
        delays.append((s - t0) * 1000)
q = sorted(delays) or [0]
spread = ",".join(f"{ms}ms:{n}" for ms, n in sorted(lockstep_ms.items()))
bins = {}  # the kills' delays in 10 ms bins
for d in delays: bins[int(d // 10) * 10] = bins.get(int(d // 10) * 10, 0) + 1
kill_spread = ",".join(f"{b}-{b + 10}ms:{n}" for b, n in sorted(bins.items()))
print(counted, passed, recovered, len(kills), len(delays), f"{statistics.median(q):.1f}", f"{q[min(len(q) - 1, int(0.99 * len(q)))]:.1f}", f"{q[-1]:.1f}", spread or "none", kill_spread or "none")
PY
)
read -r counted passed recovered kill_seen kill_safe median p99 worst spread kill_spread <<<"$result"
check "lockstep: at least $minimum repetitions while monitoring ($counted)" test "${counted:-0}" -ge "$minimum"
check "lockstep: the failsafe's command within 150 ms, every time ($passed of $counted)" test "$passed" = "$counted"
check "lockstep: monitoring again within 10 ticks of the policy's return ($recovered of $counted)" test "$recovered" = "$counted"
check "killed: $kills kills made" test "$(cat "$out/killed" 2>/dev/null)" = "$kills"
check "killed: each seen on the bus ($kill_seen)" test "$kill_seen" = "$kills"
check "killed: the failsafe's command each time ($kill_safe of $kills)" test "$kill_safe" = "$kills"
check "killed: erm-ecu ends cleanly" test "$(cat "$out/kill.status" 2>/dev/null)" = 0
echo "lockstep: $counted repetitions while monitoring, $passed in the failsafe within 150 ms (delay: repetitions $spread)," \
  "$recovered monitoring again within 10 ticks"
echo "killed (real time): last policy command to the failsafe's command: median $median ms, p99 $p99 ms, max $worst ms (delay: kills $kill_spread);" \
  "camera faults $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["camera_faults"])' "$out/kill.json" 2>/dev/null)"
[ -n "${ERM_HIL_KEEP:-}" ] && cp -r "$out" "$ERM_HIL_KEEP"
finish
