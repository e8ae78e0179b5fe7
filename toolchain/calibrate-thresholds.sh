#!/usr/bin/env bash
# ULe per location from the nominal errors that `erm-sim error-profile` wrote to PROFILE_DIR:
#   ule          = the rho = 0.995 one-sided limit of a Burr III fit (erm-model calibrate,
#                  METHOD.md section 4);
#   ule_detector = the detector's statistic's maximum on the same nominal runs + 5 % (the
#                  lowest threshold at which the detector never fired there).
# Writes the thresholds file (format erm-thresholds/1) that erm-sim (experiment, ecu) reads; erm-ecu takes its value as detector.ule.
# usage: toolchain/calibrate-thresholds.sh BIN_DIR PROFILE_DIR OUT.json
set -euo pipefail
bin="$1"
profile="$2"
out="$3"

first=1
{
  printf '{\n  "format": "erm-thresholds/1",\n  "model": "vae.safetensors",\n'
  printf '  "distribution": "burr3",\n  "rho": 0.995,\n'
  printf '  "source": "nominal e_t along the scenarios'"'"' approaches without their obstacles (erm-sim error-profile)",\n'
  printf '  "locations": {'
  for file in "$profile"/nominal_errors_*.txt; do
    location=$(basename "$file" .txt | sed 's/nominal_errors_//')
    json=$("$bin/erm-model" calibrate --errors "$file" --dist burr3 --rho 0.995 --json)
    ule=$(sed -n 's/.*"ule": \([0-9.e+-]*\).*/\1/p' <<<"$json")
    n=$(sed -n 's/.*"n": \([0-9]*\).*/\1/p' <<<"$json")
    detector=$(awk -v l="$location" '$1 == l { printf "%.6f", 1.05 * $2 }' "$profile/detector_statistic_max.txt")
    [ "$first" -eq 1 ] || printf ','
    first=0
    printf '\n    "%s": {"ule": %s, "n": %s, "ule_detector": %s}' "$location" "$ule" "$n" "$detector"
  done
  printf '\n  }\n}\n'
} >"$out"
cat "$out"
