#!/usr/bin/env bash
# The full campaign and its report: the paper's two tests at the paper's replication counts
# (Table D2) with every responder, the best variant of the method's free choices beside the
# paper-faithful setting, and sensitivity studies of Test 2's trigger distance and of the
# standstill rule (a stop ends a run only near the obstacle) and of the scenarios' lighting
# (one fixed light, ULe recalibrated under it), and all three levers at once; then
# docs/report/campaign.md (the findings in docs/report/findings.md, then every table, the
# figures and the commands) with its figures in docs/report/images/.
# usage: toolchain/campaign-report.sh BIN_DIR      (about 20 min on the 2-core machine)
# With REPORT_ONLY=1 the campaigns are not re-run: the report is assembled from build/report/.
set -euo pipefail
bin="$1"
work=build/report
images=docs/report/images
report=docs/report/campaign.md
mkdir -p "$work" "$images"
responders=bo,random,none,brake,swerve
# The best variant of the GP-UCB responder found (findings.md): the penalised rates centred on
# their mean before the GP sees them; everything else as the paper-faithful default.
variant=(--centred-targets)
variant_text="centred targets"

source "$(dirname "$0")/campaign-lib.sh"

if [ "${REPORT_ONLY:-0}" != 1 ]; then
run test1 --speed 20 --responders "$responders" --figure "$images/figure3_test1.png" --plots "$images"
run test1_variant --speed 20 --responders bo "${variant[@]}"
run test2 --speed 30 --responders "$responders" --figure "$images/figure3_test2.png"
run test2_variant --speed 30 --responders bo "${variant[@]}"
run test1_standstill_5m --speed 20 --responders "$responders" --standstill-end 5
run test1_standstill_5m_variant --speed 20 --responders bo --standstill-end 5 "${variant[@]}"
# Lighting: the same nine scenarios under one fixed light, with ULe calibrated under it the
# way ship-model.sh calibrates the shipped thresholds.
toolchain/fixed-lighting-suite.sh "$work/fixed_lighting"
"$bin/erm-sim" error-profile --model runtime/models/vae.safetensors --scenarios "$work/fixed_lighting" --runs 5 \
  --out-dir "$work/fixed_lighting_profile"
cp "$work/fixed_lighting_profile/error_vs_distance.png" "$images/fixed_lighting_error_vs_distance.png"
toolchain/calibrate-thresholds.sh "$bin" "$work/fixed_lighting_profile" "$work/fixed_lighting_thresholds.json"
run test1_fixed_lighting --speed 20 --responders "$responders" --suite "$work/fixed_lighting" \
  --thresholds "$work/fixed_lighting_thresholds.json"
run test1_fixed_lighting_variant --speed 20 --responders bo --suite "$work/fixed_lighting" \
  --thresholds "$work/fixed_lighting_thresholds.json" "${variant[@]}"
# The three scenario levers above all set in the method's favour at once: the fixed light (ULe
# under it), a standstill ends a run only within 5 m of the obstacle, and Test 2 triggered at
# 15 m. What the user's decisions could give together, not a protocol.
levers=(--suite "$work/fixed_lighting" --thresholds "$work/fixed_lighting_thresholds.json" --standstill-end 5)
run test1_all_levers --speed 20 --responders "$responders" "${levers[@]}"
run test1_all_levers_variant --speed 20 --responders bo "${levers[@]}" "${variant[@]}"
run test2_all_levers --speed 30 --responders "$responders" --manual-distance 15 "${levers[@]}"
run test2_all_levers_variant --speed 30 --responders bo --manual-distance 15 "${levers[@]}" "${variant[@]}"
for distance in 12 15; do
  run "test2_at_${distance}m" --speed 30 --reps 10 --responders bo,random,brake,swerve --manual-distance "$distance"
  run "test2_at_${distance}m_variant" --speed 30 --reps 10 --responders bo --manual-distance "$distance" "${variant[@]}"
done
fi

ule() { sed -n 's/.*"'"$2"'": {"ule": \([0-9.]*\).*/\1/p' "$1" | awk '{ printf "%.0f", $1 }'; }
wall() { sed -n 's/.*"wall_s": \([0-9.]*\).*/\1/p' "$work/$1.json" | head -1; }
{
  echo "# Campaign report: the paper's Table 1 in our simulator"
  echo
  generated_by "toolchain/campaign-report.sh build/release/bin"
  echo "model \`runtime/models/vae.ermq\` (int8), ULe per location from \`runtime/models/vae.thresholds.json\`"
  echo "(Burr III, ρ = 0.995), seed 1. Success = no collision (METHOD.md §7); Wilson 95 % intervals in brackets."
  echo
  cat docs/report/findings.md
  echo
  echo "## Test 1: 20 km/h, the detector triggers (paper's replications: 20 per scenario)"
  echo
  cat "$work/test1.md"
  echo
  echo "Wall time $(wall test1) s. Figure 3's analogue (scenario 1: e_t and its rate over the response,"
  echo "median and 25–75 % band per responder):"
  echo
  echo "![Figure 3, Test 1](images/figure3_test1.png)"
  echo
  echo "Scenario 1 from above, replications 0 and 1 of each responder (blue: the autopilot drives;"
  echo "orange: the responder; a ring: the collision):"
  echo
  for r in ${responders//,/ }; do echo "![$r, replication 0](images/topdown_s1_${r}_r0.png) ![$r, replication 1](images/topdown_s1_${r}_r1.png)"; echo; done
  echo
  echo "### The best variant ($variant_text, beyond METHOD.md), bo only"
  echo
  cat "$work/test1_variant.md"
  echo
  echo "### Sensitivity: a standstill ends a run only within 5 m of the obstacle (not the default rule)"
  echo
  echo "Elsewhere the run goes on: the autopilot drives again after the response and the detector"
  echo "re-arms. Paper's replications."
  echo
  cat "$work/test1_standstill_5m.md"
  echo
  echo "The variant ($variant_text), bo only:"
  echo
  cat "$work/test1_standstill_5m_variant.md"
  echo
  echo "### Sensitivity: one fixed light (not the paper's protocol)"
  echo
  echo "The nine scenarios with the sun at 45° elevation and 30° azimuth, brightness 1, haze 0.1 in"
  echo "every run (\`toolchain/fixed-lighting-suite.sh\`) instead of drawn per run; the same model,"
  echo "ULe calibrated under that light like the shipped thresholds (Burr III, ρ = 0.995, 5 runs per"
  echo "scenario). ULe per location, shipped (drawn lighting) → fixed light:"
  echo
  echo "| location | shipped ULe | fixed-light ULe |"
  echo "|---|---|---|"
  for location in A B C D E; do
    echo "| $location | $(ule runtime/models/vae.thresholds.json "$location") | $(ule "$work/fixed_lighting_thresholds.json" "$location") |"
  done
  echo
  echo "![e_t against distance under the fixed light](images/fixed_lighting_error_vs_distance.png)"
  echo
  cat "$work/test1_fixed_lighting.md"
  echo
  echo "The variant ($variant_text), bo only:"
  echo
  cat "$work/test1_fixed_lighting_variant.md"
  echo
  echo "## Test 2: 30 km/h, triggered manually at each scenario's distance (9 m centre to centre)"
  echo
  cat "$work/test2.md"
  echo
  echo "Wall time $(wall test2) s."
  echo
  echo "![Figure 3, Test 2](images/figure3_test2.png)"
  echo
  echo "### The best variant ($variant_text, beyond METHOD.md), bo only"
  echo
  cat "$work/test2_variant.md"
  echo
  for distance in 12 15; do
    echo "## Sensitivity: Test 2 triggered at ${distance} m instead of 9 m (10 replications; not the paper's protocol)"
    echo
    cat "$work/test2_at_${distance}m.md"
    echo
    echo "The variant ($variant_text), bo only:"
    echo
    cat "$work/test2_at_${distance}m_variant.md"
    echo
  done
  echo "## Sensitivity: all three scenario levers in the method's favour at once (not the paper's protocol)"
  echo
  echo "One fixed light (ULe calibrated under it, as above), a standstill ends a run only within 5 m"
  echo "of the obstacle, and Test 2 triggered at 15 m: what the user's three open decisions could"
  echo "give the method together, at the paper's replications."
  echo
  echo "Test 1:"
  echo
  cat "$work/test1_all_levers.md"
  echo
  echo "The variant ($variant_text), bo only:"
  echo
  cat "$work/test1_all_levers_variant.md"
  echo
  echo "Test 2 (15 m):"
  echo
  cat "$work/test2_all_levers.md"
  echo
  echo "The variant ($variant_text), bo only:"
  echo
  cat "$work/test2_all_levers_variant.md"
  echo
  echo "## Regenerate"
  echo
  echo '```sh'
  echo "make release && toolchain/campaign-report.sh build/release/bin"
  echo "# or one table: build/release/bin/erm-sim experiment --speed 20 --responders $responders --markdown t1.md"
  echo '```'
  echo
  echo "Every run of every table is in \`build/report/*.json\` after a regeneration (not committed)."
} >"$report.tmp"
# Whole or not at all: a missing campaign file stops the script above, before the old report goes.
mv "$report.tmp" "$report"
echo "report: $report"
