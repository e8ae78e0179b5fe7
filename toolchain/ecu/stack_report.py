#!/usr/bin/env python3
"""The tick's worst stack depth by the compiler's own figures: the sum of the frames along the
deepest call path from the tick's entry, over the call graph GCC writes with
-fcallgraph-info=su (one .ci file per object of the firmware image; toolchain/cmake/
ErmFirmwareImage.cmake turns it on).

Each function's frame is GCC's -fstack-usage figure for it ("static", or "dynamic,bounded" with
its bound). Indirect calls (the hal ports, the observation model, the responder: virtual calls)
are resolved by the method's name at the call site: the deepest of every function of that name
in the image stands for them, so the sum covers whichever implementation is linked in. Calls
that leave the image (the C and C++ runtimes: memcpy, expf, ...) count 0 and are listed: the
painted-stack measurement (erm-bench tick --stack-paint) includes them.

usage: stack_report.py BUILD_DIR [--root SYMBOL_TEXT] [--json]
"""
import argparse
import glob
import json
import os
import re
import sys

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)" label: "([^"]*)"')
FRAME = re.compile(r"\\n(\d+) bytes \(([a-z,]+)\)$")


def strip_file(title):
    """GCC names some functions "FILE:_Z..." where they are defined, "_Z..." where called."""
    return re.sub(r"^.*:(?=_Z)", "", title)


def load(build):
    names, frames, kinds, edges = {}, {}, {}, {}
    files = [f for f in glob.glob(os.path.join(build, "**", "*.ci"), recursive=True)]
    image = set()
    with open(os.path.join(build, "firmware_image.txt")) as f:
        image = {line.strip() for line in f if line.strip()}
    files = [f for f in files if re.search(r"CMakeFiles/([^/]+)\.dir/", f) and
             re.search(r"CMakeFiles/([^/]+)\.dir/", f).group(1) in image]
    for path in files:
        with open(path, errors="replace") as f:
            for line in f:
                m = NODE.search(line)
                if m:
                    title, label = m.groups()
                    title = strip_file(title)
                    names.setdefault(title, label.split("\\n")[0])
                    fm = FRAME.search(label)
                    if fm:
                        frames[title] = max(frames.get(title, 0), int(fm.group(1)))
                        kinds[title] = fm.group(2)
                    continue
                m = EDGE.search(line)
                if m:
                    edges.setdefault(strip_file(m.group(1)), []).append((strip_file(m.group(2)), m.group(3)))
    return files, names, frames, kinds, edges


source_cache = {}


def called_name(location):
    """The method named at an indirect call's location FILE:LINE:COLUMN."""
    m = re.match(r"(.*):(\d+):(\d+)$", location)
    if not m:
        return None
    path, line, column = m.group(1), int(m.group(2)), int(m.group(3))
    if path not in source_cache:
        try:
            with open(path, errors="replace") as f:
                source_cache[path] = f.read().split("\n")
        except OSError:
            source_cache[path] = []
    lines = source_cache[path]
    if line > len(lines):
        return None
    # GCC places the call at its opening parenthesis: the name is the identifier before it.
    found = re.search(r"(\w+)\s*$", lines[line - 1][:column - 1])
    return found.group(1) if found else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("build")
    parser.add_argument("--root", default="erm::ecu::Ecu::tick(", help="the entry: a prefix of its demangled name")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    files, names, frames, kinds, edges = load(args.build)
    if not files:
        sys.exit(f"stack_report: no .ci files of the firmware image under {args.build}")
    roots = [t for t, n in names.items() if args.root in n and t in frames]
    if not roots:
        sys.exit(f"stack_report: no function named {args.root!r} with a frame in {args.build}")

    by_method = {}
    for title, name in names.items():
        if title in frames:
            m = re.search(r"::(\w+)\(", name)
            if m:
                by_method.setdefault(m.group(1), []).append(title)

    outside, unresolved = set(), set()
    memo, active = {}, set()

    def deepest(title):
        """(bytes, path) of the deepest chain from `title`."""
        if title in memo:
            return memo[title]
        if title in active:  # recursion: the firmware has none; say so if it appears
            unresolved.add("recursion through " + names.get(title, title))
            return 0, []
        active.add(title)
        best = (0, [])
        for callee, location in edges.get(title, []):
            if callee == "__indirect_call":
                method = called_name(location)
                targets = by_method.get(method, []) if method else []
                if not targets:  # a call through a function pointer (custom schedules, test hooks)
                    unresolved.add(f"call through a pointer at {os.path.relpath(location)}")
                # A port that wraps another of its kind (LoggedCanPort around the bus) calls the
                # same method: a wrapper is not counted inside itself.
                candidates = [(t, f"{method} (indirect, {len(targets)} implementations)") for t in targets
                              if t not in active]
            elif callee in frames:
                candidates = [(callee, None)]
            else:
                outside.add(names.get(callee, callee))
                candidates = []
            for target, note in candidates:
                depth, path = deepest(target)
                if depth > best[0]:
                    best = (depth, [(target, note)] + path)
        active.discard(title)
        result = (frames.get(title, 0) + best[0], best[1])
        memo[title] = result
        return result

    root = max(roots, key=lambda t: deepest(t)[0])
    total, path = deepest(root)
    chain = [{"function": names[root], "frame_bytes": frames[root], "kind": kinds[root]}]
    for title, note in path:
        chain.append({"function": names.get(title, title), "frame_bytes": frames.get(title, 0),
                      "kind": kinds.get(title, ""), **({"via": note} if note else {})})
    report = {
        "root": names[root], "stack_bytes": total, "path": chain,
        "objects_read": len(files), "functions_with_frames": len(frames),
        "largest_frame_bytes": max(frames.values()),
        "outside_image_not_counted": sorted(outside), "unresolved": sorted(unresolved),
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print(f"deepest stack from {names[root]}: {total} bytes (GCC -fstack-usage along the call graph)")
    for step in chain:
        via = f"   [{step['via']}]" if "via" in step else ""
        print(f"  {step['frame_bytes']:6d}  {step['function'][:110]}{via}")
    print(f"calls leaving the image, not counted: {len(outside)}; unresolved: {len(unresolved)}")


if __name__ == "__main__":
    main()
