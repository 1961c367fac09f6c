#!/usr/bin/env bash
# The training issue's "it learns" check on real frames: trains on the given frames of a KITTI
# root with configs/overfit_real_frames.yaml, detects on the same frames at threshold 0.2 and
# evaluates them with `monolss eval`; fails unless the Car 2D AP R40 (Moderate, IoU 0.7) reaches
# TARGET percent of what the devkit's R40 can give with that many ground-truth cars.
#   bench/overfit_check.sh KITTI_ROOT OUT_DIR [IDS (comma-separated, default 000000..000005)] [TARGET 90]
# The devkit keeps one recall threshold per true positive (at most 41) and R40 skips the first,
# so with n valid cars a perfect detector scores 100 (n - 1) / 40 for n <= 41: 0 for one car,
# 5.0 for three. This check compares against that ceiling.
set -euo pipefail
root=${1:?KITTI root}; out=${2:?output dir}; ids=${3:-000000,000001,000002,000003,000004,000005}; target=${4:-90}
here=$(cd "$(dirname "$0")/.." && pwd)
monolss=${MONOLSS:-$here/build/release/monolss}
mkdir -p "$out"
tr ',' '\n' <<< "$ids" > "$out/split.txt"
"$monolss" train --kitti-root "$root" --train-split "$out/split.txt" --val-split "$out/split.txt" \
  --out "$out/run" --config "$here/configs/overfit_real_frames.yaml" --quiet
last=$(ls -v "$out"/run/checkpoints/checkpoint_epoch_*.pth | tail -1)
"$monolss" detect --weights "$last" --kitti-root "$root" --split "$out/split.txt" --out "$out/det" \
  --input-size 640 192 --threshold 0.2 > /dev/null
"$monolss" eval --gt-dir "$root/training/label_2" --det-dir "$out/det" --split "$out/split.txt" --classes Car \
  | tee "$out/eval.txt"
valid=$(grep -o 'valid GT [0-9]*/[0-9]*' "$out/eval.txt" | head -1 | cut -d/ -f2)
ap=$(awk '$1 == "2D" { print $3; exit }' "$out/eval.txt")
awk -v ap="$ap" -v n="$valid" -v t="$target" 'BEGIN {
  ceiling = 100 * ((n > 41 ? 41 : n) - 1) / 40
  if (ceiling <= 0) { print "only " n " valid Moderate car(s): R40 cannot tell; use frames with more cars"; exit 1 }
  ok = ap + 0 >= t / 100 * ceiling
  printf "Car 2D AP R40 Moderate %s of at most %.4f (%d valid cars): %.1f%% %s\n", ap, ceiling, n, 100 * ap / ceiling, ok ? "ok" : "FAILED"
  exit ok ? 0 : 1 }'
