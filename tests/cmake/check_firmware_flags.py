#!/usr/bin/env python3
"""The firmware image is compiled without exceptions and RTTI, with a bounded stack frame.

Reads <build>/firmware_image.txt (the targets of erm-ecu's image, written at configure time by
toolchain/cmake/ErmFirmwareImage.cmake) and <build>/compile_commands.json, and checks that
  1. every target of the image has compile commands, and each carries -fno-exceptions,
     -fno-rtti and -Wstack-usage= (a sanitizer tree: -fno-exceptions only);
  2. those flags bite: one of the image's own commands, pointed at a fixture that throws (or
     uses dynamic_cast), fails with the compiler's complaint, while a plain fixture compiles.
So a tick-path file that needs exceptions cannot build, and a target that slips out of the
image's flags fails this test.
usage: check_firmware_flags.py BUILD_DIR FIXTURE_DIR
"""
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile

REQUIRED = ("-fno-exceptions", "-fno-rtti", "-Wstack-usage=")
# Sanitizer trees keep RTTI (UBSan's vptr check needs it) and leave the frame bound out.
REQUIRED_SANITIZED = ("-fno-exceptions",)
failures = []


def check(name, ok, detail=""):
    print(("ok    " if ok else "FAIL  ") + name + ("" if ok else ": " + detail))
    if not ok:
        failures.append(name)


def compile_with(command, source, directory):
    """The image's compile command with another source and a throw-away object."""
    words, kept = shlex.split(command), []
    skip = False
    for word in words:  # without the dependency-file options: they would write beside the product
        if not skip and word not in ("-MD", "-MT", "-MF"):
            kept.append(word)
        skip = word in ("-MT", "-MF")
    with tempfile.TemporaryDirectory() as tmp:
        kept[kept.index("-o") + 1] = os.path.join(tmp, "fixture.o")
        kept[kept.index("-c") + 1] = source
        # The call graph (.ci) is written beside the object: in the temporary folder too.
        run = subprocess.run(kept, cwd=directory, capture_output=True, text=True)
    return run.returncode, run.stderr


def main():
    build, fixtures = sys.argv[1], os.path.abspath(sys.argv[2])
    with open(os.path.join(build, "firmware_image.txt")) as f:
        image = [line.strip() for line in f if line.strip()]
    with open(os.path.join(build, "compile_commands.json")) as f:
        commands = json.load(f)
    check("the image names erm-ecu and its libraries", "erm-ecu" in image and len(image) > 10, str(image))

    sanitized = any("-fsanitize=" in entry["command"] for entry in commands)
    by_target = {}
    for entry in commands:
        match = re.search(r"CMakeFiles/([^/]+)\.dir/", entry["command"])
        if match:
            by_target.setdefault(match.group(1), []).append(entry)
    for target in image:
        entries = by_target.get(target, [])
        check(f"{target}: compiled", bool(entries), "no compile command")
        for entry in entries:
            words = shlex.split(entry["command"])
            missing = [flag for flag in (REQUIRED_SANITIZED if sanitized else REQUIRED)
                       if not any(w.startswith(flag) for w in words)]
            if missing:
                check(f"{os.path.relpath(entry['file'])}: firmware flags", False, "missing " + " ".join(missing))
    check("every compile command of the image carries the firmware flags",
          not any("firmware flags" in f for f in failures))

    # The flags bite: one of the image's real commands (the node's own library).
    entry = (by_target.get("erm_ecu") or by_target[image[0]])[0]
    status, err = compile_with(entry["command"], os.path.join(fixtures, "plain.cpp"), entry["directory"])
    check("control: a plain file compiles with the image's command", status == 0, err.strip()[:300])
    status, err = compile_with(entry["command"], os.path.join(fixtures, "needs_exceptions.cpp"), entry["directory"])
    check("a file that throws does not compile in the image", status != 0 and "exception handling disabled" in err,
          f"status {status}: {err.strip()[:300]}")
    if not sanitized:
        status, err = compile_with(entry["command"], os.path.join(fixtures, "needs_rtti.cpp"), entry["directory"])
        check("a file that uses dynamic_cast does not compile in the image", status != 0 and "-fno-rtti" in err,
              f"status {status}: {err.strip()[:300]}")

    print(f"{len(failures)} failed" if failures else "all passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
