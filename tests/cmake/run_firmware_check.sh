#!/usr/bin/env bash
# The firmware-direction check (toolchain/cmake/ErmFirmwareCheck.cmake) on a fixture: it passes
# when the firmware links only firmware, and stops the configuration, naming the chain, when a
# firmware library reaches a simulator library through another (the positive control).
# usage: run_firmware_check.sh SOURCE_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../cli/checks.sh"
src="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fixture="$src/tests/cmake/firmware_check"

out=$(cmake -S "$fixture" -B "$work/ok" -DERM_SOURCE_DIR="$src" -DLINK_SIM=OFF 2>&1); status=$?
check "firmware linking firmware only: configures" test "$status" -eq 0
check "firmware linking firmware only: the check ran" grep -q "firmware targets link no host or simulator target" <<<"$out"
out=$(cmake -S "$fixture" -B "$work/bad" -DERM_SOURCE_DIR="$src" -DLINK_SIM=ON 2>&1); status=$?
check "firmware reaching sim code: the configuration fails" test "$status" -ne 0
check "firmware reaching sim code: the chain is named" grep -q "node -> codec -> plant (sim/plant)" <<<"$out"
finish
