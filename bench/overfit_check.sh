#!/usr/bin/env bash
# The training issue's "it learns" check on real frames: trains on the given frames of a KITTI
# root with configs/overfit_real_frames.yaml, evaluates on the same frames and fails unless the
# Car 2D AP R40 (Moderate, IoU 0.7) of the last evaluation reaches the target.
#   bench/overfit_check.sh KITTI_ROOT OUT_DIR [IDS (comma-separated, default 000000..000005)] [TARGET 90]
# Note: with a single car among the frames (000000 and 000003 alone) the devkit's R40 AP is 0 by
# construction (one ground truth gives one recall point, and R40 skips the point at recall 0), so
# the check needs frames with several cars.
set -euo pipefail
root=${1:?KITTI root}; out=${2:?output dir}; ids=${3:-000000,000001,000002,000003,000004,000005}; target=${4:-90}
here=$(cd "$(dirname "$0")/.." && pwd)
monolss=${MONOLSS:-$here/build/release/monolss}
mkdir -p "$out"
tr ',' '\n' <<< "$ids" > "$out/split.txt"
"$monolss" train --kitti-root "$root" --train-split "$out/split.txt" --val-split "$out/split.txt" \
  --out "$out/run" --config "$here/configs/overfit_real_frames.yaml" --quiet
last=$(grep ',Car,' "$out/run/eval_log.csv" | tail -1)
ap2d=$(cut -d, -f10 <<< "$last")
echo "last evaluation (epoch,class,3D E/M/H,BEV E/M/H,2D E/M/H): $last"
awk -v ap="$ap2d" -v t="$target" 'BEGIN { if (ap + 0 >= t) { print "Car 2D AP R40 Moderate " ap " >= " t ": ok"; exit 0 } else { print "Car 2D AP R40 Moderate " ap " < " t ": FAILED"; exit 1 } }'
