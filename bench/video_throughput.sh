#!/usr/bin/env bash
# End-to-end detection on a 1920x1080 video at the model's input size (1280x384): decode, the
# virtual camera's resampling, the network, writing results and sidecars; 2 threads. The frames
# come from a rendered drive (synth scenes --sequence --video). Baseline in the same script: the
# same frames as a folder of PNGs (--images). Medians of 3 runs; the steady rate is from the
# difference between 60 and 10 frames (weights loading cancels).
# Usage: bench/video_throughput.sh [monolss] [weights]
set -euo pipefail
B="${1:-build/release/monolss}"
W="${2:-../shared/fixtures/monolss_reference/checkpoint_zip.pth}"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
CAMERA=1000,1000,960,540
"$B" synth scenes --out "$T/drive" --frames 60 --sequence 60 --camera $CAMERA --size 1920x1080 --seed 4 \
  --video "$T/drive.mp4" >/dev/null
median() { sort -n | sed -n 2p; }
seconds() {  # seconds of one run of: monolss detect ARGS
  local start end
  start=$(date +%s.%N)
  "$B" detect --weights "$W" --intrinsics $CAMERA --threads 2 --out "$T/out" --overwrite "$@" >/dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { print b - a }'
}
for source in "video:--video $T/drive.mp4" "png folder:--images $T/drive/training/image_2"; do
  t60=$(for i in 1 2 3; do seconds ${source#*:}; done | median)
  t10=$(for i in 1 2 3; do seconds ${source#*:} --max-frames 10; done | median)
  awk -v name="${source%%:*}" -v t60="$t60" -v t10="$t10" 'BEGIN {
    printf "%-10s 60 frames in %.2f s: %.2f frames/s end to end; steady %.2f frames/s (%.0f ms per frame)\n",
           name, t60, 60 / t60, 50 / (t60 - t10), 1000 * (t60 - t10) / 50 }'
done
