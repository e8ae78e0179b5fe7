#!/usr/bin/env bash
# The instruction-count plugin (tests/bench/qemu_insn_plugin.cpp) on erm-bench tick --marks: it
# loads into this qemu, records one count per tick between the markers, and the counts are the
# same on a second run (deterministic, whatever the host is doing); a response tick costs more
# than a monitoring tick (the responder's work is inside the markers). No time is measured.
# usage: instruction_count.sh REPO_DIR OUT_DIR EMULATOR... ERM_BENCH
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../cli/checks.sh"
repo=$1 out=$2
shift 2
mkdir -p "$out"
g++ -std=c++20 -O2 -shared -fPIC -Wall -Wextra -Werror -I"$repo" -o "$out/qemu_insn_plugin.so" "$repo/tests/bench/qemu_insn_plugin.cpp"
# The emulator's words, then the plugin, then the program (the last word).
emulator=("${@:1:$#-1}") bench=${!#}
for run in 1 2; do
  "${emulator[@]}" -plugin "$out/qemu_insn_plugin.so,out=$out/run$run.txt" "$bench" tick --marks --responses 2 --json >/dev/null
done
check "the plugin wrote one line per tick" test "$(wc -l <"$out/run1.txt")" -gt 60
check "the same counts on a second run" cmp -s "$out/run1.txt" "$out/run2.txt"
check "a response step costs more than a monitoring tick" python3 -c '
import sys
rows = [tuple(map(int, l.split())) for l in open(sys.argv[1])]
monitoring = [n for tag, n in rows if tag == 0]
step30 = [n for tag, n in rows if tag == 256 + 30]
assert monitoring and step30 and min(step30) > max(monitoring) > 1_000_000, (monitoring[:3], step30)' "$out/run1.txt"
finish
