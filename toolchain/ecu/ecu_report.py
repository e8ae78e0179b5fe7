#!/usr/bin/env python3
"""make ecu's report: the aarch64 erm-ecu's manifest and footprint, and the tick's cost.

Reads what toolchain/ecu/make-ecu.sh left in OUT (the qemu runs' outputs) and the aarch64 tree,
and writes OUT/manifest.json, OUT/footprint.json and OUT/report.md (one screen: RAM, flash, CPU
per tick; the details below it).

The WCET estimate is instructions / (IPC x clock) for a named core class, with the worst tick's
count measured exactly by the qemu plugin and the IPC and clock stated below: an estimate from a
deterministic count, not a static WCET analysis (caches, DRAM and the other cores' traffic are
not modelled).
usage: ecu_report.py --repo DIR --build DIR --out DIR [--json]
"""
import argparse
import hashlib
import json
import os
import re
import statistics
import subprocess
import sys

CROSS = "aarch64-linux-gnu-"
# The core classes and the assumptions of the estimate. IPC: instructions retired per cycle
# sustained over a whole tick in the worst case -- in-order dual-issue A53: 0.5 (its int8 NEON
# GEMM sustains about 1; branchy floating-point and cache misses pull it down); out-of-order
# 3-wide A72: 1.0. Clocks: the A53 of an NXP S32G2 / Renesas R-Car class at 1.0 GHz, the A72
# of a TI TDA4VM / NXP LX2 class at 1.5 GHz (the low ends of those parts' ranges).
CORES = [
    {"core": "Cortex-A53", "clock_ghz": 1.0, "ipc": 0.5, "cpu": "cortex-a53"},
    {"core": "Cortex-A72", "clock_ghz": 1.5, "ipc": 1.0, "cpu": "cortex-a53"},
]
TICK_BUDGET_MS = 20.0  # the goal for the whole tick on an A53-class core (the period is 50 ms)


def run(*cmd, cwd=None):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=cwd).stdout


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def percentile(values, q):
    ordered = sorted(values)
    rank = max(0, min(len(ordered) - 1, int(round(q * (len(ordered) - 1)))))
    return ordered[rank]


def tick_instructions(path):
    """{kind: {median, p99, max, n}} from the plugin's "TAG INSTRUCTIONS" lines."""
    kinds = {"monitoring": [], "response_step_30": [], "response_all_steps": [], "failsafe": []}
    with open(path) as f:
        for line in f:
            tag, count = (int(x) for x in line.split())
            state, step = divmod(tag, 256)
            if state == 0:
                kinds["monitoring"].append(count)
            elif state == 1:
                kinds["response_all_steps"].append(count)
                if step == 30:
                    kinds["response_step_30"].append(count)
            else:
                kinds["failsafe"].append(count)
    return {k: {"median": statistics.median(v), "p99": percentile(v, 0.99), "max": max(v), "n": len(v)}
            for k, v in kinds.items() if v}


def sections(binary):
    sizes = {}
    for line in run(CROSS + "size", "-A", binary).splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def static_objects(binary, smallest=256):
    """The image's static objects (.data/.bss/.rodata) of at least `smallest` bytes, by owner."""
    owners, largest = {}, []
    for line in run(CROSS + "nm", "-C", "-S", "-t", "d", "--size-sort", binary).splitlines():
        m = re.match(r"\d+ (\d+) ([bBdDrR]) (.*)$", line)
        if not m:
            continue
        size, kind, name = int(m.group(1)), m.group(2), m.group(3)
        owner_match = re.match(r"(?:\w+ )?(erm::\w+)", name)
        owner = owner_match.group(1) if owner_match else "C/C++ runtime"
        section = {"b": ".bss", "d": ".data", "r": ".rodata"}[kind.lower()]
        owners.setdefault(owner, {}).setdefault(section, 0)
        owners[owner][section] += size
        if size >= smallest:
            largest.append({"object": name[:100], "bytes": size, "section": section})
    largest.sort(key=lambda o: -o["bytes"])
    return owners, largest[:12]


def compile_flags(build):
    with open(os.path.join(build, "compile_commands.json")) as f:
        for entry in json.load(f):
            if "CMakeFiles/erm_ecu.dir/" in entry["command"] and entry["file"].endswith("ecu.cpp"):
                words = entry["command"].split()[1:]
                return " ".join(w for w in words if w.startswith(("-O", "-m", "-f", "-W", "-std", "-D")))
    return "?"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repo", required=True)
    parser.add_argument("--build", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--json", action="store_true", help="print the report's figures as JSON")
    args = parser.parse_args()
    repo, build, out = args.repo, args.build, args.out
    unstripped = os.path.join(build, "bin", "erm-ecu")
    artefact = os.path.join(out, "erm-ecu")
    model = os.path.join(repo, "runtime", "models", "vae.ermq")
    thresholds = os.path.join(repo, "runtime", "models", "vae.thresholds.json")
    config = os.path.join(repo, "runtime", "ecu", "erm-ecu.conf")

    def load(name):
        with open(os.path.join(out, name)) as f:
            return json.load(f)

    revision = run("git", "rev-parse", "HEAD", cwd=repo).strip()
    dirty = bool(run("git", "status", "--porcelain", "--untracked-files=no", cwd=repo).strip())
    manifest = {
        "artefact": "erm-ecu", "target": "aarch64-linux-gnu (ARMv8-A, static)",
        "git_revision": revision + ("-dirty" if dirty else ""),
        "compiler": run(CROSS + "g++", "--version").splitlines()[0],
        "compile_flags": compile_flags(build),
        "link_flags": "-static",
        "erm_ecu_sha256": sha256(artefact),
        "model_blob": os.path.relpath(model, repo), "model_blob_sha256": sha256(model),
        "thresholds": os.path.relpath(thresholds, repo), "thresholds_sha256": sha256(thresholds),
        "config": os.path.relpath(config, repo), "config_sha256": sha256(config),
    }

    sec = sections(unstripped)
    owners, largest = static_objects(unstripped)
    check = load("check.json")
    paint = load("stack_paint.json")
    graph = load("stack_callgraph.json")
    instructions = {cpu: tick_instructions(os.path.join(out, f"tick_instructions_{cpu}.txt"))
                    for cpu in ("cortex-a53", "max")}
    worst = instructions["cortex-a53"]["response_all_steps"]["max"]
    estimates = []
    for core in CORES:
        count = instructions[core["cpu"]]["response_all_steps"]["max"]
        ms = count / (core["ipc"] * core["clock_ghz"] * 1e9) * 1e3
        estimates.append({**core, "instructions": count, "wcet_estimate_ms": round(ms, 2),
                          "share_of_period": round(ms / 50.0, 3)})

    flash = os.path.getsize(artefact) + os.path.getsize(model) + os.path.getsize(thresholds) + os.path.getsize(config)
    stack_reserved = 64 * 1024
    ram = sec.get(".data", 0) + sec.get(".bss", 0) + check["heap_in_use_bytes"] + stack_reserved
    footprint = {
        "sections_bytes": {k: sec.get(k, 0) for k in (".text", ".rodata", ".data", ".bss")},
        "erm_ecu_file_bytes": os.path.getsize(artefact),
        "static_objects_by_owner": owners, "largest_static_objects": largest,
        "heap_by_owner_bytes": {k[5:-6]: v for k, v in check.items() if k.startswith("heap_")},
        "stack": {
            "painted_high_water_bytes": paint["stack_high_water_bytes"],
            "painted_empty_thread_bytes": paint["stack_empty_thread_bytes"],
            "painted_tick_bytes": paint["stack_tick_bytes"],
            "callgraph_sum_bytes": graph["stack_bytes"], "callgraph_path": graph["path"],
            "callgraph_not_counted": graph["outside_image_not_counted"], "callgraph_unresolved": graph["unresolved"],
            "frame_bound_bytes": int(re.search(r"-Wstack-usage=(\d+)", manifest["compile_flags"]).group(1)),
        },
        "flash_bytes": flash, "ram_bytes": ram, "stack_reserved_bytes": stack_reserved,
        "instructions_per_tick": instructions, "wcet": estimates, "tick_budget_ms": TICK_BUDGET_MS,
    }
    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=2)
    with open(os.path.join(out, "footprint.json"), "w") as f:
        json.dump(footprint, f, indent=2)

    a53 = estimates[0]
    kib = lambda b: f"{b / 1024:,.0f} KiB"
    mib = lambda b: f"{b / 1048576:.1f} MiB"
    ins = instructions["cortex-a53"]
    lines = [
        "# erm-ecu for aarch64: footprint and cost per tick",
        "",
        f"**{a53['core']} @ {a53['clock_ghz']} GHz: worst tick ≈ {a53['wcet_estimate_ms']} ms** "
        f"(goal ≤ {TICK_BUDGET_MS:g} ms; the period is 50 ms) · **RAM ≈ {mib(ram)}** · **flash {mib(flash)}**",
        "",
        "| needs | figure | from |",
        "|---|---|---|",
        f"| CPU per tick | {a53['wcet_estimate_ms']} ms on {a53['core']} @ {a53['clock_ghz']} GHz; "
        f"{estimates[1]['wcet_estimate_ms']} ms on {estimates[1]['core']} @ {estimates[1]['clock_ghz']} GHz "
        f"| {worst:,} instructions, the worst tick (qemu plugin, exact), ÷ (IPC × clock) below |",
        f"| RAM | {mib(ram)} | .data + .bss {kib(sec.get('.data', 0) + sec.get('.bss', 0))}, heap after start-up "
        f"{kib(check['heap_in_use_bytes'])} (measured under qemu), stack reserved {kib(stack_reserved)} |",
        f"| flash | {mib(flash)} | erm-ecu {kib(os.path.getsize(artefact))} (static, stripped) + model "
        f"{kib(os.path.getsize(model))} + thresholds and configuration |",
        f"| stack of the tick | {paint['stack_tick_bytes']:,} B painted; {graph['stack_bytes']:,} B by the call graph "
        f"| frame bound {footprint['stack']['frame_bound_bytes']:,} B per function (-Wstack-usage) |",
        "",
        f"Build: `{manifest['compiler']}`, `{manifest['compile_flags']}`, revision {manifest['git_revision'][:12]}. "
        "Measured under qemu-aarch64 (`-cpu cortex-a53`) on the build host; instruction counts are the "
        "same on every run, times are not measured there.",
        "",
        "## Instructions per tick (erm-bench tick --marks, qemu plugin)",
        "",
        "| tick | CPU | median | p99 | max | ticks |",
        "|---|---|---|---|---|---|",
    ]
    for cpu, label in (("cortex-a53", "A53 (NEON)"), ("max", "dot product (A55/A76 class)")):
        for kind in ("monitoring", "response_step_30", "response_all_steps"):
            s = instructions[cpu].get(kind)
            if s:
                lines.append(f"| {kind.replace('_', ' ')} | {label} | {s['median']:,.0f} | {s['p99']:,} | {s['max']:,} | {s['n']} |")
    lines += [
        "",
        "WCET estimate = worst tick's instructions ÷ (IPC × clock). Assumptions: IPC 0.5 on the in-order "
        "dual-issue A53 (its int8 NEON GEMM sustains about 1; branchy floating point and cache misses pull it "
        "down), 1.0 on the out-of-order A72; clocks at the low end of automotive parts (A53 1.0 GHz: "
        "NXP S32G2, Renesas R-Car class; A72 1.5 GHz: TI TDA4VM class). Not modelled: cache and DRAM "
        "contention from other cores, interrupts. The A72 figure uses the A53 path's count (no dot product).",
        "",
        f"Responder's share at step 30 (median): {ins['response_step_30']['median'] - ins['monitoring']['median']:,.0f} "
        f"instructions over a monitoring tick's {ins['monitoring']['median']:,.0f} (the VAE's).",
        "",
        "## Sections and static objects (aarch64-linux-gnu-size -A, nm)",
        "",
        "| section | bytes |",
        "|---|---|",
    ]
    lines += [f"| {k} | {v:,} |" for k, v in footprint["sections_bytes"].items()]
    lines += ["", "| owner | .data | .bss | .rodata |", "|---|---|---|---|"]
    for owner, parts in sorted(owners.items(), key=lambda kv: -sum(kv[1].values()))[:10]:
        lines.append(f"| {owner} | {parts.get('.data', 0):,} | {parts.get('.bss', 0):,} | {parts.get('.rodata', 0):,} |")
    lines += ["", "## Heap taken at start-up, by owner (erm-ecu --check --json under qemu; none after)", "",
              "| owner | bytes |", "|---|---|"]
    lines += [f"| {k} | {v:,} |" for k, v in footprint["heap_by_owner_bytes"].items()]
    lines += ["", "## Stack of the tick", "",
              f"- Painted (erm-bench tick --stack-paint, every tick kind run): high-water {paint['stack_high_water_bytes']:,} B, "
              f"of which an empty thread's start frames and TLS {paint['stack_empty_thread_bytes']:,} B: the ticks "
              f"{paint['stack_tick_bytes']:,} B.",
              f"- Call graph (GCC -fcallgraph-info=su, toolchain/ecu/stack_report.py): {graph['stack_bytes']:,} B along "
              f"{' → '.join(p['function'].split('(')[0].split(' ')[-1] for p in graph['path'])}; calls leaving the image "
              f"(libc, libm) not counted: {len(graph['outside_image_not_counted'])}; calls through pointers "
              f"(custom schedules, test hooks) unresolved: {len(graph['unresolved'])}.",
              "", "## Manifest", "", "```json", json.dumps(manifest, indent=2), "```", ""]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines))
    if args.json:
        print(json.dumps({"manifest": manifest, "footprint": footprint}, indent=2))
    else:
        print("\n".join(lines[:12]))


if __name__ == "__main__":
    sys.exit(main())
