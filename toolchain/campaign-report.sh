#!/usr/bin/env bash
# The second campaign and its report, under the decided protocol (METHOD.md section 8, D1-D6):
# Table 1 at the paper's replication counts for bo, random, none and the two heuristics (full
# brake, swerve), the detector's false alarms on nominal drives, then each earlier choice once as
# a sensitivity: the method's variants (D1's unit, D2's mean and kernel fit), the first
# campaign's end rule (D4) and arming rule, Test 2's trigger at 9 and 15 m (D5), and the
# robustness suite's drawn light (D3). Writes docs/report/campaign.md: one page of results
# (docs/report/findings.md, written by hand from these tables, then the generated tables), the
# details below it, figures in docs/report/images/. Test 1 runs with the paper's detector (the
# reproduction) and once more with the product default (docs/report/detector.md) beside it.
# usage: toolchain/campaign-report.sh BIN_DIR      (about 35 min on the 2-core machine)
# With REPORT_ONLY=1 the campaigns are not re-run: the report is assembled from build/report/.
set -euo pipefail
bin="$1"
work=build/report
images=docs/report/images
report=docs/report/campaign.md
mkdir -p "$work" "$images"
responders=bo,random,none,brake,swerve
variants=bo-fixed,bo-zero,bo-centred,bo-mse255
robustness=(--suite sim/scenarios/robustness)

source "$(dirname "$0")/campaign-lib.sh"

if [ "${REPORT_ONLY:-0}" != 1 ]; then
paper=(--detector paper)  # Test 1's reproduction and its sensitivities
run test1 --speed 20 --responders "$responders" "${paper[@]}" --figure "$images/figure3_test1.png" --plots "$images"
run test1_product --speed 20 --responders "$responders" --detector product
run test2 --speed 30 --responders "$responders" --figure "$images/figure3_test2.png"
run false_alarms --speed 20 --false-alarms "${paper[@]}"
run false_alarms_product --speed 20 --false-alarms --detector product
# A study of the cause, not a protocol: the same drives with the lamp posts left out of the frame.
run false_alarms_without_poles --speed 20 --false-alarms --camera-without-poles "${paper[@]}"
run test1_variants --speed 20 --responders "$variants" "${paper[@]}"
run test2_variants --speed 30 --responders "$variants"
run test1_first_end_rule --speed 20 --responders bo,random,brake,swerve --end-rule first-campaign "${paper[@]}"
run test1_window_full --speed 20 --responders bo,random,brake,swerve --arming window-full "${paper[@]}"
run test2_at_9m --speed 30 --responders bo,random,brake,swerve --manual-distance 9
run test2_at_15m --speed 30 --responders bo,random,brake,swerve --manual-distance 15
run robustness_test1 --speed 20 --responders "$responders" "${robustness[@]}" "${paper[@]}"
run robustness_test2 --speed 30 --responders "$responders" "${robustness[@]}"
run robustness_false_alarms --speed 20 --false-alarms "${robustness[@]}" "${paper[@]}"
fi

wall() { sed -n 's/.*"wall_s": \([0-9.]*\).*/\1/p' "$work/$1.json" | head -1; }
total_wall() {
  local sum=0
  for f in "$work"/*.json; do sum=$(awk -v a="$sum" -v b="$(sed -n 's/.*"wall_s": \([0-9.]*\).*/\1/p' "$f" | head -1)" 'BEGIN { print a + b }'); done
  awk -v s="$sum" 'BEGIN { printf "%.0f", s / 60 }'
}
# section FILE HEADING: the lines of a campaign's Markdown from HEADING to the next blank line
# after its table (the table itself, without what follows).
section() { awk -v h="$2" 'index($0, h) == 1 { on = 1 } on { print } on && /^\|/ { table = 1 } on && table && !/^\|/ { exit }' "$1"; }
table1() { toolchain/report/table1.py "$work/$1.json" "$work/$2.json" "${@:3}"; }

{
  echo "# Campaign report: Table 1 under the decided protocol"
  echo
  generated_by "toolchain/campaign-report.sh build/release/bin"
  echo "model \`runtime/models/vae.ermq\` (int8), ULe per location from \`runtime/models/vae.thresholds.json\`,"
  echo "seed 1, $(total_wall) min of campaigns. The first campaign (the earlier protocol) is in [first-campaign.md](first-campaign.md)."
  echo
  cat docs/report/findings.md
  echo
  echo "## Table 1"
  echo
  echo "Test 1 with the paper's detector (the reproduction) and with the product default beside it. **What"
  echo "differs:** the product's detector watches e_t over the drivable corridor ahead and fires on 3 errors in"
  echo "a row above a ULe calibrated to 0.5 false alarms an hour; the paper's extrapolates the whole frame's e_t"
  echo "against its 99.5 % quantile, which lamp posts cross hundreds of times an hour ([detector.md](detector.md))."
  echo
  table1 test1 test2 bo random none brake swerve --product "$work/test1_product.json"
  echo
  echo "## Where the successes and failures come from"
  echo
  echo "Test 1 (the detector triggers):"
  echo
  section "$work/test1.md" "How the runs ended"
  section "$work/test1.md" "Successes / runs by the bumper gap"
  echo
  echo "Test 2 (the trigger at 12 m, a 7.3 m bumper gap for a car):"
  echo
  section "$work/test2.md" "How the runs ended"
  echo "The detector on nominal drives: each scenario's approach with the camera blind to the obstacle,"
  echo "no response, 50 drives per scenario (targets: ≤ 5 % fired, ≤ 1 false alarm an hour). The paper's rule:"
  echo
  cat "$work/false_alarms.md"
  echo
  echo "The product default:"
  echo
  cat "$work/false_alarms_product.md"
  echo
  echo "The same drives with the lamp posts left out of the camera's frames (\`--camera-without-poles\`,"
  echo "a study of the cause, not a protocol) and the with-post thresholds, which are 1.1–2.3 times those"
  echo "re-fitted without the posts (with re-fitted thresholds the share is far higher: [detector.md](detector.md)):"
  echo
  cat "$work/false_alarms_without_poles.md"
  echo
  echo "The shipped VAE's nominal e_t along the approaches (\`runtime/models/vae.profile.json\`, 5 runs per"
  echo "scenario) against its ULe and the paper's (Table D2), in METHOD.md D1's unit:"
  echo
  python3 - <<'PY'
import json
profile = json.load(open("runtime/models/vae.profile.json"))["nominal_by_location"]
ule = json.load(open("runtime/models/vae.thresholds.json"))["locations"]
paper = {"A": "35", "B": "38", "C": "38", "D": "29", "E": "32"}
print("| location | nominal median | nominal p99 | nominal max | detector's statistic, max | ULe (Burr III, ρ = 0.995) | paper's ULe |")
print("|---|---|---|---|---|---|---|")
for loc, p in profile.items():
    print(f"| {loc} | {p['median']:.1f} | {p['p99']:.1f} | {p['max']:.1f} | {p['detector_statistic_max']:.1f} | {ule[loc]['ule']:.1f} | {paper[loc]} |")
PY
  echo
  echo "The motorcycle and the street sign barely lift e_t (\`docs/images/vae_error_vs_distance.png\`):"
  echo "the sign's 0.9 × 0.6 m plate is about 3 × 2 pixels at 10 m from the camera, a limit of the"
  echo "64 × 64 frame rather than of the model."
  echo
  echo "## Sensitivities: each earlier choice once"
  echo
  echo "### The method: D1's unit and D2's mean and kernel"
  echo
  echo "bo-fixed: the kernel not fitted (length-scale 0.1, output scale 0.01); bo-zero: the first"
  echo "campaign's GP (zero mean, kernel not fitted); bo-centred: bo-zero with the penalised rates centred"
  echo "on their mean (the first campaign's best variant); bo-mse255: the rates in the first campaign's"
  echo "unit of e_t (×65025/12288), so that they weigh 5.3 times as much against the age penalty."
  echo
  table1 test1_variants test2_variants bo-fixed bo-zero bo-centred bo-mse255
  echo
  echo "### D4: the first campaign's end rule (a 1 s standstill anywhere, or the episode's end, is a success)"
  echo
  section "$work/test1_first_end_rule.md" "| scenario"
  echo
  section "$work/test1_first_end_rule.md" "How the runs ended"
  echo "### The arming rule: the detector armed whenever its window is full (the first campaign's)"
  echo
  section "$work/test1_window_full.md" "| scenario"
  echo
  section "$work/test1_window_full.md" "How the runs ended"
  echo "### D5: Test 2 triggered at 9 m and at 15 m instead of 12 m"
  echo
  echo "9 m:"
  echo
  section "$work/test2_at_9m.md" "| scenario"
  echo
  echo "15 m:"
  echo
  section "$work/test2_at_15m.md" "| scenario"
  echo
  echo "### D3: the robustness suite (the light drawn per run, the same thresholds)"
  echo
  table1 robustness_test1 robustness_test2 bo random none brake swerve
  echo
  echo "False alarms under the drawn light:"
  echo
  cat "$work/robustness_false_alarms.md"
  echo
  echo "## Details"
  echo
  echo "### Test 1: every table (wall time $(wall test1) s)"
  echo
  cat "$work/test1.md"
  echo
  echo "Figure 3's analogue (scenario 1: e_t and its rate over the response, median and 25–75 % band):"
  echo
  echo "![Figure 3, Test 1](images/figure3_test1.png)"
  echo
  echo "Scenario 1 from above, replications 0 and 1 (blue: the policy drives; orange: the responder;"
  echo "a ring: the collision):"
  echo
  for r in ${responders//,/ }; do echo "![$r, replication 0](images/topdown_s1_${r}_r0.png) ![$r, replication 1](images/topdown_s1_${r}_r1.png)"; echo; done
  echo "### Test 2: every table (wall time $(wall test2) s)"
  echo
  cat "$work/test2.md"
  echo
  echo "![Figure 3, Test 2](images/figure3_test2.png)"
  echo
  echo "## Regenerate"
  echo
  echo '```sh'
  echo "make release && toolchain/campaign-report.sh build/release/bin"
  echo "# one table: build/release/bin/erm-sim experiment --speed 20 --responders $responders --markdown t1.md"
  echo '```'
  echo
  echo "Every run of every table is in \`build/report/*.json\` after a regeneration (not committed)."
} >"$report.tmp"
# Whole or not at all: a missing campaign file stops the script above, before the old report goes.
mv "$report.tmp" "$report"
echo "report: $report"
