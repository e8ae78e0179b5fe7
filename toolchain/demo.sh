#!/usr/bin/env bash
# make demo: the main job. A short run of the paper's campaign with the shipped model:
#   1. the nine scenarios as the camera sees them (contact sheet);
#   2. Test 1 at 20 km/h under the decided protocol (METHOD.md section 8): the nine scenarios x
#      the paper's 20 replications x the GP-UCB responder (bo), random actions and no action, in
#      closed loop: autopilot, camera, int8 VAE, the product's detector (3 of the last 3 errors
#      over the corridor ahead above ULe, per location from runtime/models/vae.thresholds.json;
#      docs/report/detector.md), the firmware's supervisor; prints Table 1 beside the paper's,
#      how the runs ended and where the detector fired, writes every run as JSON, the Figure 3
#      analogue and top-down plots of scenario 1 (about a minute here); then GP-UCB once more
#      with the paper's detector (the reproduction), and both columns side by side;
#   3. the firmware node beside the simulated vehicle: erm-sim ecu runs scenario 1 with erm-ecu's
#      node and configuration (the product's detector) on a loopback CAN bus, its telemetry and
#      transitions written out; erm-ecu --check, the firmware binary's own start-up.
# Both tests, every responder and the sensitivities: toolchain/campaign-report.sh (README).
# usage: toolchain/demo.sh BIN_DIR      (outputs in build/demo/)
set -euo pipefail
bin="$1"
out=build/demo
mkdir -p "$out"

echo "== 1. the nine scenarios at their manual trigger distance"
"$bin/erm-sim" contact-sheet --out "$out/contact_sheet.png"

echo "== 2. Test 1 (20 km/h, detector trigger): 9 scenarios x 20 replications x bo, random, none"
"$bin/erm-sim" experiment --speed 20 --responders bo,random,none --detector product \
  --model runtime/models/vae.ermq --thresholds runtime/models/vae.thresholds.json \
  --json "$out/campaign_20kmh.json" --figure "$out/figure3_scenario1.png" --plots "$out"
echo
echo "   GP-UCB with the paper's detector (METHOD.md section 4: the reproduction)"
"$bin/erm-sim" experiment --speed 20 --responders bo --detector paper \
  --model runtime/models/vae.ermq --thresholds runtime/models/vae.thresholds.json \
  --json "$out/campaign_20kmh_paper_detector.json" >"$out/campaign_20kmh_paper_detector.txt"
echo
echo "   Test 1, both detectors (the product's: 3 of 3 corridor errors over a ULe calibrated to 0.5 false"
echo "   alarms an hour; the paper's: its quadratic extrapolation on the whole frame, ULe the 99.5 % quantile):"
toolchain/report/detector_columns.py "$out/campaign_20kmh.json" "$out/campaign_20kmh_paper_detector.json"

echo
echo "== 3. erm-sim ecu: the firmware node and the simulated vehicle, scenario 1, lockstep"
"$bin/erm-sim" ecu --config runtime/ecu/erm-ecu.conf --scenario 1 \
  --telemetry "$out/ecu_telemetry.csv" --transitions "$out/ecu_transitions.csv"
ule_a=$(python3 -c 'import json; print(json.load(open("runtime/models/vae.thresholds.json"))["locations"]["A"]["ule_product"])')
"$bin/erm-ecu" --config runtime/ecu/erm-ecu.conf --set "detector.ule=$ule_a" --check

echo
echo "outputs in $out/: contact_sheet.png, campaign_20kmh.json (every run), campaign_20kmh_paper_detector.json,"
echo "  figure3_scenario1.png, topdown_s1_*.png (scenario 1 from above), ecu_telemetry.csv, ecu_transitions.csv"
