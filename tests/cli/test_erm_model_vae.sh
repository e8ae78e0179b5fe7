#!/usr/bin/env bash
# erm-model train and infer end to end on a tiny dataset from erm-sim: the files a run leaves
# (model, checkpoint, card), resume, inference on a rendered frame, and one-line errors for
# bad options, datasets, images and models.
# usage: test_erm_model_vae.sh ERM_MODEL_DIR ERM_SIM_DIR SCENARIO_DIR
set -u
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
model_bin="$1/erm-model"
sim_bin="$2/erm-sim"
scenarios="$3"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# expect_error CODE PATTERN -- command...: exit status CODE, one line on stderr matching PATTERN.
expect_error() {
  local code="$1" pattern="$2"
  shift 3
  local err status
  err=$("$@" 2>&1 >/dev/null)
  status=$?
  if [ "$status" -ne "$code" ] || ! grep -qE -- "$pattern" <<<"$err" || [ "$(wc -l <<<"$err")" -ne 1 ]; then
    echo "FAIL: $* -> exit $status (want $code), stderr:"
    echo "$err" | head -n 5
    failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}

"$sim_bin" dataset --frames 80 --out "$work/ds.bin" --seed 4 >/dev/null 2>&1
check "dataset written" test -s "$work/ds.bin"

# One epoch: model, checkpoint and card appear; the JSON has the epoch's validation error.
out=$("$model_bin" train --dataset "$work/ds.bin" --out "$work/m.safetensors" --epochs 1 --batch 8 \
  --validation 0.25 --revision abc123 --json 2>"$work/train.log")
check "train exits 0" test $? -eq 0
check "train JSON has validation_mse" grep -qE '"validation_mse": [0-9]' <<<"$out"
check "model written" test -s "$work/m.safetensors"
check "checkpoint written" test -s "$work/m.ckpt.safetensors"
check "card names the revision and frames" grep -q '"git_revision": "abc123"' "$work/m.card.json"
check "card counts validation frames" grep -q '"validation_frames": 20' "$work/m.card.json"
check "progress bar on stderr" grep -q 'epoch 1/1 \[####################\] 100%' "$work/train.log"

# Resume to two epochs: only epoch 2 runs, and the card now says 2.
"$model_bin" train --dataset "$work/ds.bin" --out "$work/m.safetensors" --epochs 2 --batch 8 \
  --validation 0.25 --resume "$work/m.ckpt.safetensors" 2>"$work/resume.log"
check "resume runs epoch 2 only" grep -q 'epochs 2\.\.2' "$work/resume.log"
check "card after resume" grep -q '"epochs": 2' "$work/m.card.json"
expect_error 2 'epochs: 2 are already done' -- "$model_bin" train --dataset "$work/ds.bin" --out "$work/m2.safetensors" \
  --epochs 2 --batch 8 --resume "$work/m.ckpt.safetensors"

# Fine-tuning from a model (no Adam state): numbering continues from its erm.epochs (2).
"$model_bin" train --dataset "$work/ds.bin" --out "$work/tuned.safetensors" --epochs 3 --batch 8 \
  --validation 0.25 --init "$work/m.safetensors" 2>"$work/init.log"
check "init runs epoch 3 only" grep -q 'epochs 3\.\.3' "$work/init.log"
check "card names the initial model" grep -q '"init_model": ".*m\.safetensors"' "$work/tuned.card.json"
check "card after init" grep -q '"epochs": 3' "$work/tuned.card.json"
check "fine-tuning changed the weights" bash -c "! cmp -s '$work/m.safetensors' '$work/tuned.safetensors'"
expect_error 2 'epochs: 2 are already done' -- "$model_bin" train --dataset "$work/ds.bin" --out "$work/m3.safetensors" \
  --epochs 2 --batch 8 --init "$work/m.safetensors"
expect_error 2 'init: not with --resume' -- "$model_bin" train --dataset "$work/ds.bin" --out "$work/m3.safetensors" \
  --epochs 4 --batch 8 --init "$work/m.safetensors" --resume "$work/m.ckpt.safetensors"
# A model whose erm.epochs is not a count: the same-length edit keeps the header valid, so only
# the field is wrong, and the error names the file and the field.
LC_ALL=C sed 's/"erm\.epochs":"2"/"erm.epochs":"x"/' "$work/m.safetensors" >"$work/bad_epochs.safetensors"
check "the edit changed the metadata" bash -c "! cmp -s '$work/m.safetensors' '$work/bad_epochs.safetensors'"
expect_error 1 "bad_epochs.safetensors: metadata erm.epochs: not an epoch count, got 'x'" -- "$model_bin" train \
  --dataset "$work/ds.bin" --out "$work/m4.safetensors" --epochs 4 --batch 8 --init "$work/bad_epochs.safetensors"

# Inference on a rendered camera frame.
"$sim_bin" render --scenario "$scenarios/scenario_1.json" --out "$work/frame.png" >/dev/null
out=$("$model_bin" infer --model "$work/m.safetensors" --image "$work/frame.png" --out "$work/recon.png" --json)
check "infer JSON has error" grep -qE '"error": [0-9]' <<<"$out"
check "reconstruction written" test -s "$work/recon.png"
check "text output" grep -qE '^e_t [0-9]' <<<"$("$model_bin" infer --model "$work/m.safetensors" --image "$work/frame.png")"

# The int8 model: quantize (report with per-layer SQNR), infer on it, and its agreement along an approach.
out=$("$model_bin" quantize --model "$work/m.safetensors" --calib "$work/ds.bin" --out "$work/m.ermq" \
  --frames 16 --check-frames 8 --json)
check "quantize JSON has per-layer SQNR" grep -qE '"sqnr_db": [0-9-]' <<<"$out"
check "blob written" test -s "$work/m.ermq"
out=$("$model_bin" infer --model "$work/m.ermq" --image "$work/frame.png" --json)
check "int8 infer JSON" grep -qE '"precision": "int8"' <<<"$out"
mkdir -p "$work/one"
cp "$scenarios/scenario_1.json" "$work/one/"
# The paper's ULe and the product default's (with the block naming the detector it is for).
printf '{"format": "erm-thresholds/1", "product_detector": {"signal": "corridor", "rule": "persistence", "window_size": 15, "median_window": 1, "persistence_count": 3, "persistence_window": 3}, "locations": {"A": {"ule": 300, "ule_product": 300}}}\n' >"$work/thresholds.json"
"$sim_bin" error-profile --model "$work/m.safetensors" --int8 "$work/m.ermq" --scenarios "$work/one" --runs 1 \
  --thresholds "$work/thresholds.json" --out-dir "$work/profile" 2>/dev/null
check "profile figures" test -s "$work/profile/error_vs_distance.png" -a -s "$work/profile/reconstructions.png"
check "nominal errors of location A" test -s "$work/profile/nominal_errors_A.txt"
check "profile.json has the int8 agreement" grep -qE '"same_decision_fraction": [0-9]' "$work/profile/profile.json"
check "profile.json has a positive detail reference" grep -qE '"blur_3x3_median": [1-9]' "$work/profile/profile.json"
"$sim_bin" error-profile --model "$work/m.safetensors" --scenarios "$work/one" --runs 1 --yaw-offset -10 \
  --out-dir "$work/profile_yawed" 2>/dev/null
check "profile.json has the turned view's error" grep -qE '"yaw_offset_deg": -10, "yawed_median": [1-9]' \
  <<<"$(tr -d '\n ' <"$work/profile_yawed/profile.json" | sed 's/,/, /g; s/:/: /g')"
expect_error 2 'yaw-offset: must be in \[-90, 0\) or \(0, 90\] degrees, got 0' -- "$sim_bin" error-profile \
  --model "$work/m.safetensors" --scenarios "$work/one" --yaw-offset 0 --out-dir "$work/x"
printf '{"format": "erm-thresholds/1", "locations": {"A": {"ule": "high"}}}\n' >"$work/bad_thresholds.json"
expect_error 1 'bad_thresholds\.json.*locations\.A\.ule' -- "$sim_bin" error-profile --model "$work/m.safetensors" \
  --scenarios "$work/one" --thresholds "$work/bad_thresholds.json" --out-dir "$work/profile"
expect_error 2 'percentile: must be in \(0\.9, 1\], got 0\.5' -- "$model_bin" quantize --model "$work/m.safetensors" \
  --calib "$work/ds.bin" --out "$work/x.ermq" --percentile 0.5
# The campaign tool on one scenario: Table 1's JSON keys, and its options' one-line errors.
"$sim_bin" experiment --suite "$work/one" --reps 1 --responders bo,none --model "$work/m.ermq" \
  --thresholds "$work/thresholds.json" --first-action policy --json "$work/t1.json" >/dev/null 2>&1
check "experiment JSON has summary.bo.success_pct" grep -qE '"success_pct": [0-9]' "$work/t1.json"
check "experiment JSON has every run" grep -q '"responder": "none"' "$work/t1.json"
expect_error 2 'first-action: expected neutral, policy or random' -- "$sim_bin" experiment --suite "$work/one" \
  --model "$work/m.ermq" --thresholds "$work/thresholds.json" --first-action fly
expect_error 2 'responders: unknown responder .fly.' -- "$sim_bin" experiment --suite "$work/one" \
  --model "$work/m.ermq" --thresholds "$work/thresholds.json" --responders bo,fly
expect_error 2 "speed: must be 20 .Test 1. or 30 .Test 2., got '25'" -- "$sim_bin" experiment --suite "$work/one" --speed 25
expect_error 2 "end-rule: expected paper or first-campaign, got 'late'" -- "$sim_bin" experiment --suite "$work/one" \
  --model "$work/m.ermq" --thresholds "$work/thresholds.json" --end-rule late
expect_error 2 "hold-ticks: expected an integer in \\[1, 30\\], got '0'" -- "$sim_bin" experiment --suite "$work/one" \
  --model "$work/m.ermq" --thresholds "$work/thresholds.json" --hold-ticks 0
check "experiment JSON records the end rule (D4 by default)" grep -q '"end_rule": "paper"' "$work/t1.json"
check "experiment JSON records the typical actuators" grep -q '"steer_lag_s": 0.1,' "$work/t1.json"
"$sim_bin" experiment --suite "$work/one" --reps 1 --responders brake,hold:0:1,hold:1:0,hold:0.5:0.5 --model "$work/m.ermq" \
  --thresholds "$work/thresholds.json" --actuators instant --json "$work/t1_instant.json" \
  --objective-map "$work/objective.png" >/dev/null 2>&1
check "experiment runs a held action" grep -q '"responder": "hold:0:1"' "$work/t1_instant.json"
check "held actions give the objective's pick" grep -qE '"objective_pick": "hold:' "$work/t1_instant.json"
check "objective map written" test -s "$work/objective.png"
expect_error 2 "objective-map: needs hold:A1:A2 responders, got 'bo'" -- "$sim_bin" experiment --suite "$work/one" \
  --model "$work/m.ermq" --thresholds "$work/thresholds.json" --responders bo --objective-map "$work/x.png"
check "experiment JSON records the instant actuators" grep -qE '"steer_lag_s": 0,.*"max_steer_rate_radps": 20' \
  <<<"$(tr -d '\n' <"$work/t1_instant.json")"
expect_error 2 "responders: unknown responder 'hold:2:0'" -- "$sim_bin" experiment --suite "$work/one" \
  --model "$work/m.ermq" --thresholds "$work/thresholds.json" --responders hold:2:0
expect_error 2 "actuators: expected typical or instant, got 'slow'" -- "$sim_bin" experiment --suite "$work/one" \
  --model "$work/m.ermq" --thresholds "$work/thresholds.json" --actuators slow
# The obstacle's share: Test 2 only, twice the runs, a row per responder in the JSON.
"$sim_bin" experiment --suite "$work/one" --speed 30 --reps 1 --responders hold:0:0.5,hold:0:0 --model "$work/m.ermq" \
  --obstacle-share --json "$work/t2_share.json" --objective-map "$work/objective_t2.png" \
  --obstacle-share-map "$work/share_t2.png" >"$work/t2_share.txt" 2>/dev/null
check "obstacle share map written" test -s "$work/share_t2.png"
for responder in hold:0:0.5 hold:0:0; do
  check "obstacle share of $responder in the JSON" grep -qE "\"responder\":\"$responder\",\"runs\":1,\"early_rate_seen_p50\"" \
    <<<"$(tr -d '\n ' <"$work/t2_share.json")"
done
check "obstacle share printed" grep -q "hold:0:0: early error-rate .* with the obstacle unseen" "$work/t2_share.txt"
check "both sets of runs counted" grep -q "^4 runs in" "$work/t2_share.txt"
expect_error 2 "obstacle-share: needs --speed 30" -- "$sim_bin" experiment --suite "$work/one" \
  --model "$work/m.ermq" --thresholds "$work/thresholds.json" --obstacle-share
expect_error 2 "obstacle-share-map: needs --obstacle-share$" -- "$sim_bin" experiment \
  --suite "$work/one" --speed 30 --responders hold:0:0.5 --obstacle-share-map "$work/y.png"
expect_error 2 "obstacle-share-map: needs hold:A1:A2 responders, got 'bo'" -- "$sim_bin" experiment \
  --suite "$work/one" --speed 30 --responders bo --obstacle-share --obstacle-share-map "$work/y.png"
cp "$work/m.ermq" "$work/flipped.ermq"
printf '\x01' | dd of="$work/flipped.ermq" bs=1 seek=100000 conv=notrunc 2>/dev/null
expect_error 1 'flipped\.ermq: .*CRC' -- "$model_bin" infer --model "$work/flipped.ermq" --image "$work/frame.png"

# Bad input: one line each, naming what is wrong.
"$sim_bin" render --scenario "$scenarios/scenario_1.json" --scale 2 --out "$work/big.png" >/dev/null
expect_error 1 'big\.png: 128x128 pixels; the VAE reads 64x64' -- "$model_bin" infer --model "$work/m.safetensors" --image "$work/big.png"
head -c 5000 "$work/m.safetensors" >"$work/cut.safetensors"
expect_error 1 'cut\.safetensors' -- "$model_bin" infer --model "$work/cut.safetensors" --image "$work/frame.png"
expect_error 1 'm\.ckpt\.safetensors: tensor .optimizer\.adam\.' -- "$model_bin" infer --model "$work/m.ckpt.safetensors" --image "$work/frame.png"
expect_error 2 'lr: must be > 0, got -1' -- "$model_bin" train --dataset "$work/ds.bin" --out "$work/x.safetensors" --lr -1
expect_error 2 'validation: must be in \[0, 1\), got 1' -- "$model_bin" train --dataset "$work/ds.bin" --out "$work/x.safetensors" --validation 1
expect_error 1 'missing\.bin' -- "$model_bin" train --dataset "$work/missing.bin" --out "$work/x.safetensors"
expect_error 1 'fewer than one batch of 32' -- "$model_bin" train --dataset "$work/ds.bin" --out "$work/x.safetensors" --max-frames 20
cp "$work/ds.bin" "$work/flipped.bin"
printf '\x55' | dd of="$work/flipped.bin" bs=1 seek=5000 conv=notrunc 2>/dev/null
expect_error 1 'flipped\.bin: .*(CRC|checksum)' -- "$model_bin" train --dataset "$work/flipped.bin" --out "$work/x.safetensors"
check "no model left by failed runs" test ! -e "$work/x.safetensors"

# Bad input and faults (issue 18).
# A float model with one NaN weight is refused at load, naming the file and the tensor.
python3 - "$work/m.safetensors" "$work/nan.safetensors" <<'PY'
import json, struct, sys
data = bytearray(open(sys.argv[1], "rb").read())
n = struct.unpack("<Q", data[:8])[0]
begin = json.loads(data[8:8 + n])["encoder.conv1.weight"]["data_offsets"][0]
data[8 + n + begin + 4 * 3:8 + n + begin + 4 * 4] = struct.pack("<f", float("nan"))
open(sys.argv[2], "wb").write(data)
PY
expect_error 1 "nan\.safetensors: tensor 'encoder\.conv1\.weight': element 3 is NaN" -- "$model_bin" infer \
  --model "$work/nan.safetensors" --image "$work/frame.png"
# A PNG of a few dozen bytes whose header claims 16384 x 16384 pixels (805 MB of RGB) is refused on
# its header: within 600 MB of address space, where decoding it could not even start.
python3 - "$work/huge.png" <<'PY'
import struct, sys, zlib
def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 16384, 16384, 1, 0, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
PY
expect_error 1 'huge\.png: 16384x16384 pixels; the VAE reads 64x64' -- bash -c \
  "ulimit -v 600000; '$model_bin' infer --model '$work/m.safetensors' --image '$work/huge.png'"
mkdir -p "$work/adir"
expect_error 1 'adir: is a directory' -- "$model_bin" infer --model "$work/adir" --image "$work/frame.png"
expect_error 1 'adir: is a directory' -- "$model_bin" infer --model "$work/m.safetensors" --image "$work/adir"
# Outputs on a full disk: an error, and the device node given as the output is still there.
if full_device "$work/full"; then
  expect_error 1 "full: write failed: No space left on device" -- "$model_bin" infer --model "$work/m.safetensors" \
    --image "$work/frame.png" --out "$work/full"
  check "a failed PNG write leaves the device node" test -c "$work/full"
  err=$("$sim_bin" experiment --suite "$work/one" --reps 1 --responders none --model "$work/m.ermq" \
    --thresholds "$work/thresholds.json" --json "$work/full" 2>&1 >/dev/null); status=$?
  check "a failed report write: exit 1" test "$status" -eq 1
  check "a failed report write: the last line names it" one_line_naming "$(tail -n 1 <<<"$err")" "$work/full" "write failed"
  check "a failed report write leaves the device node" test -c "$work/full"
fi
# Output paths are tried before the campaign: the error names the path, not the missing model the
# campaign would have met first.
for option in json markdown figure objective-map; do
  expect_error 1 "no/such/dir/out: cannot write" -- "$sim_bin" experiment --suite "$work/one" --reps 1 \
    --responders hold:0:0 --model "$work/missing.ermq" --thresholds "$work/thresholds.json" --$option "$work/no/such/dir/out"
done
: >"$work/plain_file"
expect_error 1 "plain_file/plots: cannot write" -- "$sim_bin" experiment --suite "$work/one" --reps 1 \
  --responders none --model "$work/missing.ermq" --thresholds "$work/thresholds.json" --plots "$work/plain_file/plots"
expect_error 1 "plain_file/profile: cannot write" -- "$sim_bin" error-profile --model "$work/m.safetensors" \
  --scenarios "$work/one" --runs 1 --out-dir "$work/plain_file/profile"
printf '{"locations": {"A": {"ule": 300}}}\n' >"$work/no_format.json"
expect_error 1 "no_format\.json: missing field 'format'" -- "$sim_bin" experiment --suite "$work/one" --reps 1 \
  --responders none --model "$work/m.ermq" --thresholds "$work/no_format.json"

finish
