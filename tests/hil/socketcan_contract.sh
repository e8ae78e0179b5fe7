#!/usr/bin/env bash
# The SocketCAN driver on a real vcan: erm_test_socketcan_contract (the hal::CanPort contract and
# the socket's own cases: filters, own frames, error frames and bus-off, timestamps, drops, FD),
# natively where ERM_VCAN_IFACE names a vcan, else in the HIL VM. Without a vcan the binary
# only warns "not run", so this script also requires that the socket cases did run.
# usage: socketcan_contract.sh TEST_BIN REPO
set -u
test_bin="$1"
repo="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -n "${ERM_VCAN_IFACE:-}" ]; then
  "$test_bin" >"$work/guest.log" 2>&1
  status=$?
elif [ "${ERM_HIL_VM:-1}" != 0 ]; then
  mkdir "$work/bin" && cp "$test_bin" "$work/bin/"
  "$repo/toolchain/hil/vm.sh" --bin "$work/bin" --out "$work/out" -- "/erm/bin/${test_bin##*/}" >/dev/null
  status=$?
  cp "$work/out/guest.log" "$work/guest.log" 2>/dev/null
else
  echo "socketcan_contract: not run: ERM_HIL_VM=0 and no vcan named by ERM_VCAN_IFACE"
  exit 77
fi
cat "$work/guest.log" 2>/dev/null | tail -n 5
if grep -q "not run" "$work/guest.log" 2>/dev/null; then
  echo "FAIL: the socket cases did not run"
  exit 1
fi
exit "$status"
