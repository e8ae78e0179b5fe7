#!/usr/bin/env bash
# make demo: the main job. Until the closed loop exists (issue 7) this is the detection demo:
#   1. nominal reconstruction errors: 5,000 draws of the paper's fitted Burr III
#      (a stand-in for a nominal drive until the simulator and the VAE exist);
#   2. ULe calibrated from them (distribution chosen by AIC, rho = 0.995);
#   3. an approach to an obstacle: 100 nominal ticks, then e_t rising quadratically;
#      the detector replayed over it, reporting when it fires and how early. Consecutive
#      camera frames are alike, so e_t drifts rather than jumps from tick to tick: the
#      nominal part is a moving average of 8 draws, not independent draws.
# usage: toolchain/demo.sh BIN_DIR      (outputs in build/demo/)
set -euo pipefail
bin="$1"
out=build/demo
mkdir -p "$out"
paper="c=16.926,d=1.115,loc=-0.103,scale=25.985"

echo "== 1. nominal errors: 5000 draws of Burr III($paper)"
"$bin/erm-model" sample --dist burr3 --params "$paper" --n 5000 --seed 1 --out "$out/nominal_errors.txt"

echo "== 2. calibrate ULe (rho = 0.995, distribution by AIC)"
"$bin/erm-model" calibrate --errors "$out/nominal_errors.txt" --dist auto --rho 0.995 | tee "$out/calibration.txt"
"$bin/erm-model" calibrate --errors "$out/nominal_errors.txt" --dist auto --rho 0.995 --json > "$out/calibration.json"
ule=$(sed -n 's/.*"ule": \([0-9.]*\).*/\1/p' "$out/calibration.json")

echo "== 3. approach: 100 nominal ticks, then e_t += 0.04 * (tick - 100)^2"
"$bin/erm-model" sample --dist burr3 --params "$paper" --n 167 --seed 2 |
  awk '{ d[NR % 8] = $1 } NR >= 8 { t = NR - 7; e = 0; for (k in d) e += d[k] / 8;
         if (t > 100) e += 0.04 * (t - 100) ^ 2; printf "%d,%.4f\n", t, e }' |
  { echo "tick,error"; cat; } > "$out/approach.csv"
"$bin/erm-model" detect --errors "$out/approach.csv" --column error --ule "$ule" | tee "$out/detection.txt"
crossed=$(awk -F, -v u="$ule" 'NR > 101 && $2 > u { print $1; exit }' "$out/approach.csv")
fired=$("$bin/erm-model" detect --errors "$out/approach.csv" --column error --ule "$ule" --json |
        sed -n 's/.*"first_fire_tick": \([0-9]*\).*/\1/p')
if [ -n "$fired" ] && [ -n "$crossed" ]; then
  echo "   the error itself first exceeded ULe at tick $crossed: detected $((crossed - fired)) ticks" \
       "($(awk -v n=$((crossed - fired)) 'BEGIN { print n / 20 }') s at 20 Hz) before"
fi
echo
echo "outputs in $out/: nominal_errors.txt calibration.txt calibration.json approach.csv detection.txt"
