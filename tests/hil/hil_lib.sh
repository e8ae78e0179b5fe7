# Shared by the HIL tests' host scripts (faults.sh, silence.sh, two_process.sh; sourced, from the
# repository's root): where their runs happen, and reading what they leave.

# run_on_vcan NAME RUN_SCRIPT BIN_DIR OUT_DIR ARGS...: tests/hil/RUN_SCRIPT BIN_DIR IFACE OUT_DIR
# ARGS... natively on $ERM_VCAN_IFACE when it names a vcan, else in the HIL VM
# (toolchain/hil/vm.sh, with --timeout $HIL_VM_TIMEOUT when set). With ERM_HIL_VM=0 and no vcan
# it exits 77 (CTest: skipped). Returns the run's exit status.
run_on_vcan() {
  local name=$1 script=$2 bin=$3 out=$4
  shift 4
  if [ -n "${ERM_VCAN_IFACE:-}" ]; then
    echo "$name: natively on $ERM_VCAN_IFACE"
    "tests/hil/$script" "$bin" "$ERM_VCAN_IFACE" "$out" "$@"
  elif [ "${ERM_HIL_VM:-1}" != 0 ]; then
    echo "$name: in the HIL VM"
    toolchain/hil/vm.sh --bin "$bin" --out "$out" ${HIL_VM_TIMEOUT:+--timeout "$HIL_VM_TIMEOUT"} -- \
      "/erm/repo/tests/hil/$script" /erm/bin vcan0 /erm/out "$@"
  else
    echo "$name: not run: ERM_HIL_VM=0 and no vcan named by ERM_VCAN_IFACE"
    exit 77
  fi
}

# json_field FILE KEY.SUBKEY: a value of a JSON file ("null" when absent or unreadable).
json_field() {
  python3 -c 'import json,sys
try: v=json.load(open(sys.argv[1]))
except Exception: v=None
for k in sys.argv[2].split("."): v = v.get(k) if isinstance(v, dict) else None
print(json.dumps(v))' "$1" "$2"
}

# ule_at LOCATION: the calibrated ULe of a location (A..E) for erm-ecu's default detector (the
# product's: key ule_product), as erm-sim reads it.
ule_at() {
  python3 -c 'import json,sys; print(repr(json.load(open("runtime/models/vae.thresholds.json"))["locations"][sys.argv[1]]["ule_product"]))' "$1"
}
