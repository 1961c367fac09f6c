#!/usr/bin/env bash
# A paired ablation on synthetic scenes: the same seed, data and schedule
# (configs/synthetic_small.yaml), once with the setting under test on and once off, both runs
# side by side (one core each). Prints the last evaluation of each.
#   bench/synthetic_ablation.sh OUT_DIR [SETTING (default lss.enabled)] [ON OFF (default "true false")] [FRAMES 400] [TRAIN_FRAMES 200]
#   e.g. bench/synthetic_ablation.sh runs/mixup dataset.mixup "0.5 0"
set -euo pipefail
out=${1:?output dir}; setting=${2:-lss.enabled}; values=${3:-true false}; frames=${4:-400}; train_frames=${5:-200}
here=$(cd "$(dirname "$0")/.." && pwd)
monolss=${MONOLSS:-$here/build/release/monolss}
mkdir -p "$out"
[ -d "$out/scenes" ] || "$monolss" synth scenes --out "$out/scenes" --frames "$frames" --seed 1 --size 1242x375
head -n "$train_frames" "$out/scenes/ImageSets/train.txt" > "$out/train_split.txt"
for value in $values; do
  "$monolss" train --kitti-root "$out/scenes" --train-split "$out/train_split.txt" --val-split val \
    --out "$out/$setting=$value" --config "$here/configs/synthetic_small.yaml" --set "$setting=$value" \
    --quiet > "$out/$setting=$value.log" 2>&1 &
done
wait
for value in $values; do
  echo "$setting=$value: $(grep ',Car,' "$out/$setting=$value/eval_log.csv" | tail -1)"
done
