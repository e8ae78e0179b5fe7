#!/usr/bin/env bash
# Regenerates the shipped VAE and everything derived from it, in one command:
#   1. a nominal dataset: erm-sim dataset (one simulated hour, 72,000 frames, seed 12) under the
#      paper suite's fixed light (METHOD.md D3), half of the 5 s drives on the scenarios'
#      approaches, 30 % of them starting turned or displaced (the last dataset the shipped model
#      was trained on);
#   2. training: erm-model train (batch 32, Adam 1e-3, KL weight 1) -> runtime/models/vae.safetensors,
#      its model card vae.card.json;
#   3. the nine scenarios' error profiles: erm-sim error-profile (e_t with and without the
#      obstacle along each approach) -> nominal errors per location;
#   4. ULe per location: erm-model calibrate (Burr III, rho = 0.995, METHOD.md section 4), and
#      beside it ule_detector (the detector's statistic's maximum on the nominal runs + 5 %)
#      -> runtime/models/vae.thresholds.json;
#   5. the int8 model: erm-model quantize (512 nominal frames, ranges at the 0.99999 quantiles) -> vae.ermq, its
#      accuracy report vae.quantize.json;
#   6. the figures with those thresholds, and the int8 model's agreement along the same runs
#      -> docs/images/vae_error_vs_distance.png, docs/images/vae_reconstructions.png,
#      runtime/models/vae.profile.json.
# Step 2 trains EPOCHS from scratch at one learning rate. The shipped model took eight resumed runs
# over five datasets (its card, vae.card.json, and the README's "The VAE" list them); re-derive
# steps 3-6 for it with SKIP_TRAIN=1.
# With SKIP_TRAIN=1 steps 1-2 are skipped (re-derive everything from the model in MODELS_DIR).
# A candidate model is derived the same way without touching the shipped one: put its
# vae.safetensors in a directory of its own and run with MODELS_DIR (and FIGURES_DIR) there.
# usage: [SKIP_TRAIN=1] [MODELS_DIR=runtime/models] [FIGURES_DIR=docs/images] [WORK_DIR=build/ship-model]
#        toolchain/ship-model.sh BIN_DIR [EPOCHS]
# Takes about EPOCHS x 2.5 min on the 2-core machine, plus a minute for the dataset.
set -euo pipefail
bin="$1"
epochs="${2:-12}"
work="${WORK_DIR:-build/ship-model}"
models="${MODELS_DIR:-runtime/models}"
figures="${FIGURES_DIR:-docs/images}"
mkdir -p "$work" "$models" "$figures"

dataset="$work/nominal_72k_seed12_fixed_approach.ermds"
if [ ! -s "$dataset" ]; then
  echo "== 1. nominal dataset (72,000 frames)"
  "$bin/erm-sim" dataset --frames 72000 --seed 12 --drive-s 5 --lighting fixed --heading-offset-deg 20 \
    --lateral-offset-m 1.0 --perturbed-share 0.3 --approach-share 0.5 --out "$dataset"
fi

if [ "${SKIP_TRAIN:-0}" != 1 ]; then
  echo "== 2. train $epochs epochs"
  "$bin/erm-model" train --dataset "$dataset" --out "$models/vae.safetensors" --epochs "$epochs" \
    --checkpoint "$work/vae.ckpt.safetensors" --revision "$(git rev-parse HEAD 2>/dev/null || echo unknown)"
fi

echo "== 3. error profiles of the nine scenarios"
"$bin/erm-sim" error-profile --model "$models/vae.safetensors" --runs 5 --out-dir "$work/profile"
echo "== 4. ULe per location (Burr III, rho = 0.995)"
"$(dirname "$0")/calibrate-thresholds.sh" "$bin" "$work/profile" "$models/vae.thresholds.json"
echo "== 5. int8 model"
"$bin/erm-model" quantize --model "$models/vae.safetensors" --calib "$dataset" --out "$models/vae.ermq" --percentile 0.99999
"$bin/erm-model" quantize --model "$models/vae.safetensors" --calib "$dataset" --out "$models/vae.ermq" --percentile 0.99999 --json \
  >"$models/vae.quantize.json"
echo "== 6. figures with the thresholds; int8 agreement"
"$bin/erm-sim" error-profile --model "$models/vae.safetensors" --runs 5 --out-dir "$work/profile" \
  --thresholds "$models/vae.thresholds.json" --int8 "$models/vae.ermq" --json | tee "$work/profile.json"
cp "$work/profile/error_vs_distance.png" "$figures/vae_error_vs_distance.png"
cp "$work/profile/reconstructions.png" "$figures/vae_reconstructions.png"
cp "$work/profile.json" "$models/vae.profile.json"
echo "shipped: $models/vae.safetensors, vae.card.json, vae.thresholds.json, vae.ermq, vae.quantize.json,"
echo "         vae.profile.json; figures in $figures/"
