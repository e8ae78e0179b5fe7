#!/usr/bin/env bash
# The soak on a real vcan (issue 29; the run is soak_run.sh, natively where ERM_VCAN_IFACE names
# a vcan, else in the HIL VM): erm-ecu in real time for TICKS ticks (default 12,000: 10 minutes)
# while erm-sim serve drives episode after episode, each with a fault drawn from SEED (policy
# silence, camera freeze, bus-off, bad frames, the simulator killed, none). From the bus as
# recorded, with bounds in erm's own ticks (a VM under TCG ends some ticks late):
#   - every silence of the policy (a gap of 250 ms or more between PolicyCommands: the injected
#     ones, every episode's end, every kill) and every frozen camera is answered by the
#     failsafe's command within 4 of erm's commands after the last policy command or frame;
#     ErmStatus names the camera for a freeze;
#   - no actuator frame while bus-off, the failsafe's command first after the restart;
#   - every bad frame counted by its kind (those on the bus while erm-ecu ran); every episode
#     monitored again (40 of erm's ticks or more beside the vehicle);
#   - erm-ecu (memory locked, as on a vehicle) ends cleanly after its ticks, every serve not
#     killed exits 0, and its resident set stays flat: at the last episode as at the middle one
#     (a page more at most).
# usage: soak.sh BIN_DIR REPO [TICKS] [SEED]      (make hil-volume runs it; not in make test)
set -u
bin="$1"
repo="$2"
ticks="${3:-12000}"
seed="${4:-1}"
source "$repo/tests/cli/checks.sh"
source "$repo/tests/hil/hil_lib.sh"
cd "$repo" || exit 1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Episodes of at most 300 ticks with the gaps between them: twice as many as TICKS needs.
episodes=$(python3 - "$ticks" "$seed" <<'PY'
import random, sys
ticks, seed = int(sys.argv[1]), int(sys.argv[2])
rng = random.Random(seed)
kinds = ["silence", "freeze", "busoff", "badframes", "kill", "none"]
print(" ".join(f"{rng.choice(kinds)}:{rng.randint(1, 9)}:{rng.randint(1, 10**6)}:{rng.uniform(2, 6):.1f}"
               for _ in range(2 * ticks // 300 + 4)))
PY
)
# shellcheck disable=SC2086 # one argument per episode
HIL_VM_TIMEOUT=$((ticks / 20 * 4 + 600)) run_on_vcan soak soak_run.sh "$bin" "$work/out" "$(ule_at A)" "$ticks" $episodes
out="$work/out"

result=$(python3 - "$out" <<'PY'
import json, statistics, sys
out = sys.argv[1]
frames = []  # (time, id, data), error frames included
for line in open(f"{out}/soak.log"):
    t, _, frame = line.split()
    can_id, data = frame.split("#", 1)
    frames.append((float(t.strip("()")), can_id, data))
state = lambda d: int(d[8:10], 16) & 3
safe = lambda d: state(d) == 2 and d[0:8] == "00000080"  # full brake, wheels straight
commands = [(i, t, d) for i, (t, c, d) in enumerate(frames) if c == "120"]
policy = [(i, t) for i, (t, c, _) in enumerate(frames) if c == "110"]
episodes = {int(l.split()[0]): l.split() for l in open(f"{out}/episodes.txt")}
markers = [(i, int(d, 16)) for i, (t, c, d) in enumerate(frames) if c == "7F0"]
problems = []

def answered(after, name, camera=False):  # the failsafe within 4 of erm's commands after frame index `after`
    nxt = [(i, t, d) for i, t, d in commands if i > after][:4]
    if len(nxt) < 4:
        return None  # erm-ecu had ended
    hit = next(((i, t) for i, t, d in nxt if safe(d)), None)
    if hit is None:
        problems.append(f"{name}: no failsafe in erm's 4 commands after {frames[after][0]:.3f}")
        return False
    if camera:  # ErmStatus (after each command) names the stale camera in the same 4 ticks
        status = [d for t, c, d in frames[after + 1:] if c == "140"][:4]
        if not any(int(d[10:12], 16) & 1 for d in status):
            problems.append(f"{name}: ErmStatus never named the camera")
            return False
    return (hit[1] - frames[after][0]) * 1000, [i for i, _, _ in nxt].index(hit[0]) + 1

silences = []
for (i, t), (j, u) in zip(policy, policy[1:] + [(None, None)]):
    if j is not None and u - t < 0.25:
        continue
    r = answered(i, f"silence after {t:.3f}")
    if r: silences.append(r)
freezes = []
busoffs = 0
bounds = [i for i, _ in markers] + [len(frames)]
for k, ((m, _), end) in enumerate(zip(markers, bounds[1:]), 1):  # the k-th marker opens episode k
    kind = episodes.get(k, [None, None])[1]
    mine = [i for i, _ in policy if m < i < end]
    if kind == "freeze":  # serve's tick n sends the n-th PolicyCommand; ticks 34..39 of every 40 send no frame
        for w in range(len(mine) // 40):
            r = answered(mine[40 * w + 33], f"episode {k}: freeze {w + 1}", camera=True)
            if r: freezes.append(r)
    if kind == "busoff":
        off = next((i for i in range(m, end) if frames[i][1] == "20000040"), None)
        on = next((i for i in range(m, end) if frames[i][1] == "20000100"), None)
        if off is None or on is None:
            problems.append(f"episode {k}: bus-off's error frames not on the bus")
        else:
            during = [i for i, t, d in commands if off < i < on and frames[off][0] + 0.2 < t]
            first = next((d for i, t, d in commands if i > on), None)
            if during: problems.append(f"episode {k}: {len(during)} actuator frames while bus-off")
            if first is not None and state(first) != 2: problems.append(f"episode {k}: the first command after the restart not the failsafe's")
            busoffs += first is not None  # else erm-ecu had done its ticks
    span = [t for i, t in policy if m < i < end]
    live = [d for i, t, d in commands if m < i < end and span and span[0] <= t <= span[-1]]  # erm beside the vehicle
    if len(live) >= 40 and not any(state(d) == 0 for d in live):
        problems.append(f"episode {k} ({kind}): never monitored in {len(live)} ticks beside the vehicle")
# The injected bad frames (soak_run.sh's), as the bus carried them: those before erm-ecu's last
# tick read the bus count, those after its end do not (the last tick's reads end before its send).
bad_crc = {"9999008000000000", "9999008000000AFF", "99990080000001FF"}
def injected(before):
    crc = sum(1 for t, c, d in frames if c == "110" and d in bad_crc and t < before)
    return crc, sum(1 for t, c, d in frames if c == "110" and len(d) == 14 and t < before)
(crc_lo, short_lo), (crc_hi, short_hi) = injected(commands[-2][1]), injected(commands[-1][1])
rss = [int(l.split()[1]) for l in open(f"{out}/rss.txt") if len(l.split()) == 2]
summary = json.load(open(f"{out}/soak.json"))
q = lambda xs, p: sorted(xs)[min(len(xs) - 1, int(p * len(xs)))] if xs else 0
ms = [m for m, _ in silences + freezes]
ticks = [n for _, n in silences + freezes]
kinds = {}
for e in episodes.values(): kinds[e[1]] = kinds.get(e[1], 0) + 1
served = [e for e in episodes.values() if e[1] != "kill"]
print(json.dumps({
    "problems": problems, "episodes": len(episodes), "kinds": kinds,
    "serve_failures": sum(e[5] != "0" for e in served), "kills": kinds.get("kill", 0),
    "silences": len(silences), "freezes": len(freezes), "busoffs": busoffs,
    "answer_ms": {"median": statistics.median(ms) if ms else 0, "p99": q(ms, 0.99), "max": max(ms, default=0)},
    "answer_ticks": {n: ticks.count(n) for n in sorted(set(ticks))},
    # erm-ecu's start-up (model, lock, first paths) ends during the first episodes; a leak, at any
    # rate per tick or per fault, shows as growth from the middle of the soak to its end.
    "rss_kb": {"first": rss[0] if rss else 0, "half": rss[len(rss) // 2] if rss else 0, "last": rss[-1] if rss else 0,
               "max": max(rss, default=0)},
    "ecu_ticks": summary.get("ticks"), "deadline_misses": summary.get("deadline_misses"),
    "crc": summary.get("rejected_by_reason", {}).get("crc_mismatch"), "short": summary.get("rejected_by_reason", {}).get("wrong_length"),
    "crc_on_bus": f"{crc_lo}-{crc_hi}", "short_on_bus": f"{short_lo}-{short_hi}",
    "counts_match": crc_lo <= summary.get("rejected_by_reason", {}).get("crc_mismatch", -1) <= crc_hi
                    and short_lo <= summary.get("rejected_by_reason", {}).get("wrong_length", -1) <= short_hi,
}))
PY
)
echo "$result" >"$work/result.json"
field() {  # field KEY.SUBKEY: a value of the result (JSON for a list or an object)
  python3 -c 'import json,sys
v = json.load(open(sys.argv[1]))
for k in sys.argv[2].split("."): v = v[k]
print(json.dumps(v) if isinstance(v, (dict, list)) else v)' "$work/result.json" "$1"
}
check "erm-ecu ends cleanly after its ticks" test "$(cat "$out/soak.status" 2>/dev/null)" = 0
check "erm-ecu ran its $ticks ticks ($(field ecu_ticks))" test "$(field ecu_ticks)" = "$ticks"
check "every serve not killed exits 0 ($(field serve_failures) failed)" test "$(field serve_failures)" = 0
check "every fault answered within its bound: $(field problems)" test "$(field problems)" = "[]"
check "a silence at least at each episode's end ($(field silences) in $(field episodes) episodes)" test "$(field silences)" -ge $(($(field episodes) - 1))
check "freezes seen ($(field freezes))" test "$(field freezes)" -ge 1
check "bus-offs seen ($(field busoffs))" test "$(field busoffs)" -ge 1
check "bad frames counted as the bus carried them while erm ran: CRC $(field crc) of $(field crc_on_bus), short $(field short) of $(field short_on_bus) ($(cat "$out/sent_crc") and $(cat "$out/sent_short") sent)" \
  test "$(field counts_match)" = True
rss_half=$(field rss_kb.half) rss_last=$(field rss_kb.last)
check "resident set flat: ${rss_last} kB at the last episode, ${rss_half} kB at the middle one (a page more at most)" \
  test "$rss_last" -le $((rss_half + 4))
echo "soak: $(field ecu_ticks) ticks, $(field episodes) episodes $(field kinds); deadline misses $(field deadline_misses)"
echo "soak: $(field silences) silences, $(field freezes) freezes and $(field busoffs) bus-offs answered; in ms $(field answer_ms), in erm's commands $(field answer_ticks)"
echo "soak: resident set $(field rss_kb) kB"
echo "soak: resident set at each episode's start (episode:kB): $(awk '{ print $1 ":" $2 }' "$out/rss.txt" | tr '\n' ' ')"
[ -n "${ERM_HIL_KEEP:-}" ] && cp -r "$out" "$ERM_HIL_KEEP" && cp "$work/result.json" "$ERM_HIL_KEEP/"
finish
