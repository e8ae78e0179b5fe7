#!/usr/bin/env bash
# Writes the nine paper scenarios with their lighting fixed (a sensitivity study, not the
# paper's protocol): the sun at 45 deg elevation and 30 deg azimuth, brightness 1, haze 0.1,
# the middle of the ranges every run otherwise draws from. Everything else is unchanged. The
# paper does not say its CARLA runs varied the weather; ours draw it per run, and that
# run-to-run variation is part of the nominal band the detector's ULe has to clear.
# usage: toolchain/fixed-lighting-suite.sh OUT_DIR [SCENARIO_DIR]
set -euo pipefail
out="$1"
scenarios="${2:-sim/scenarios}"
mkdir -p "$out"
for file in "$scenarios"/scenario_*.json; do
  sed -E \
    -e 's/("sun_elevation_deg": )\[[^]]*\]/\1[45.0, 45.0]/' \
    -e 's/("sun_azimuth_deg": )\[[^]]*\]/\1[30.0, 30.0]/' \
    -e 's/("brightness": )\[[^]]*\]/\1[1.0, 1.0]/' \
    -e 's/("haze": )\[[^]]*\]/\1[0.1, 0.1]/' \
    "$file" >"$out/$(basename "$file")"
  # Every one of the four ranges must have been found and fixed: [v, v].
  [ "$(grep -cE '"(sun_elevation_deg|sun_azimuth_deg|brightness|haze)": \[([0-9.]+), \2\]' "$out/$(basename "$file")")" -eq 4 ] ||
    { echo "fixed-lighting-suite: $file: a lighting range was not found" >&2; exit 1; }
done
echo "fixed-lighting suite: $out"
