#!/usr/bin/env bash
# The objective study: does the quantity the method minimises (the error-rate, METHOD.md
# section 5) point towards the actions that avoid the obstacle, and does the vehicle's actuator
# speed decide the method's result? Two sets of campaigns (erm-sim experiment, seed 1):
#   1. The same car with actuators that answer within a tick (--actuators instant): Test 1 and
#      Test 2 at the paper's replication counts, every responder, and the centred variant.
#   2. Twenty-five actions held through the whole response (responders hold:A1:A2 on a 5 x 5
#      grid of the action square) beside bo, random, none and the swerve, 10 replications: which
#      of them succeed, and what error-rate each shows early in the response. In Test 2 (the
#      trigger at the same place for every responder) with the typical and the instant
#      actuators, and in Test 1. In Test 2 with the typical car each run is also run with the
#      camera blind to the obstacle (--obstacle-share): what the obstacle adds to the rate.
# Then docs/report/objective.md with its maps in docs/report/images/ (the findings themselves
# are in docs/report/findings.md).
# usage: toolchain/objective-study.sh BIN_DIR      (about 25 min on the 2-core machine)
# With REPORT_ONLY=1 the campaigns are not re-run: the report is assembled from build/objective/.
set -euo pipefail
bin="$1"
work=build/objective
images=docs/report/images
report=docs/report/objective.md
mkdir -p "$work" "$images"
responders=bo,random,none,brake,swerve
grid=bo,random,none,swerve
for a1 in 0 0.25 0.5 0.75 1; do
  for a2 in 0 0.25 0.5 0.75 1; do grid="$grid,hold:$a1:$a2"; done
done

source "$(dirname "$0")/campaign-lib.sh"

if [ "${REPORT_ONLY:-0}" != 1 ]; then
run test1_instant --speed 20 --responders "$responders" --actuators instant
run test1_instant_variant --speed 20 --responders bo-centred --actuators instant
run test2_instant --speed 30 --responders "$responders" --actuators instant
run test2_instant_variant --speed 30 --responders bo-centred --actuators instant
run grid_test2 --speed 30 --reps 10 --responders "$grid" --objective-map "$images/objective_test2.png" --obstacle-share \
  --obstacle-share-map "$images/objective_test2_share.png"
run grid_test2_instant --speed 30 --reps 10 --responders "$grid" --actuators instant \
  --objective-map "$images/objective_test2_instant.png"
run grid_test1 --speed 20 --reps 10 --responders "$grid" --objective-map "$images/objective_test1.png"
fi

# A campaign's Markdown from its early error-rate table on: the line on the held actions, their
# comparison with the pick in the same draws and, when run, the obstacle's share; not the table
# by the bumper gap that follows in Test 1.
early_rates() {
  awk '/^The error-rate early in the response/ { on = 1 } /^Successes \/ runs by the bumper gap/ { on = 0 } on' "$work/$1.md"
}
average() {  # average NAME: Table 1's average row
  grep '^| \*\*average\*\*' "$work/$1.md"
}
average_of_one() {  # average_of_one NAME: the average of a one-responder campaign, e.g. 23.3
  average "$1" | tr -d '|* ' | sed 's/average//'
}
header() {  # header NAME: Table 1's header and rule
  sed -n '1,2p' "$work/$1.md"
}
{
  echo "# The objective study: what the method minimises, and what avoids the obstacle"
  echo
  generated_by "toolchain/objective-study.sh build/release/bin"
  echo "model \`runtime/models/vae.ermq\` (int8), ULe from \`runtime/models/vae.thresholds.json\`, seed 1."
  echo "What it shows is discussed in [findings.md](findings.md) (\"The objective points away from"
  echo "avoidance\"); the campaigns of the paper's protocol are in [campaign.md](campaign.md)."
  echo
  echo "## Actuators that answer within a tick (\`--actuators instant\`; not the paper's protocol)"
  echo
  echo "The same car with no throttle, brake or steering lag and a steering rate of 20 rad/s"
  echo "(lock to lock in 58 ms), so each one-tick action takes its full effect at once, as METHOD.md"
  echo "§5's one-tick credit assumes. The typical car: lags 0.3 / 0.2 / 0.1 s, 0.6 rad/s. Paper's"
  echo "replications, Table 1's average row (the full tables in \`build/objective/\`)."
  echo
  echo "Test 1 (20 km/h, the detector triggers):"
  echo
  header test1_instant
  average test1_instant
  echo
  echo "GP-UCB with centred targets (\`bo-centred\`): $(average_of_one test1_instant_variant) %."
  echo
  echo "Test 2 (30 km/h, manual trigger at 9 m):"
  echo
  header test2_instant
  average test2_instant
  echo
  echo "GP-UCB with centred targets (\`bo-centred\`): $(average_of_one test2_instant_variant) %."
  echo
  early_rates test2_instant
  echo
  for case in "grid_test2:Test 2, the typical car:objective_test2" \
              "grid_test2_instant:Test 2, instant actuators:objective_test2_instant" \
              "grid_test1:Test 1, the typical car:objective_test1"; do
    IFS=: read -r name title picture <<<"$case"
    echo "## Held actions: $title (10 replications per scenario)"
    echo
    echo "Each hold:A1:A2 holds one action through the whole response (a1: 0 full brake … 1 full"
    echo "throttle; a2: 0 full left … 1 full right). Left: success % (average over the scenarios);"
    echo "right: the median over runs of the mean error-rate in the first 10 response steps."
    echo
    echo "![held actions, $title](images/$picture.png)"
    echo
    early_rates "$name"
    echo
    if [ "$name" = grid_test2 ]; then
      echo "The same early rates in two parts, on one colour scale: left, the rate of the same runs with the"
      echo "camera blind to the obstacle (the view changing as the car moves); right, what the obstacle adds."
      echo
      echo "![held actions, $title: the rate's two parts](images/objective_test2_share.png)"
      echo
    fi
  done
  echo "## Regenerate"
  echo
  echo '```sh'
  echo "make release && toolchain/objective-study.sh build/release/bin"
  echo "# one map: build/release/bin/erm-sim experiment --speed 30 --reps 10 \\"
  echo "#   --responders hold:0:0.5,hold:0.5:0,hold:0.5:0.5,hold:0.5:1 --objective-map map.png"
  echo '```'
} >"$report.tmp"
# Whole or not at all: a missing campaign file stops the script above, before the old report goes.
mv "$report.tmp" "$report"
echo "report: $report"
