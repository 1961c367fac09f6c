#!/usr/bin/env bash
# One ground plane per image, per video, or per window of frames: refine-eval on synthetic drives
# (monolss synth scenes --sequence: objects moving, the road's grade changing slowly) with
# detector-like predictions (monolss synth predictions). Usage: bench/sequence_ground_plane.sh [monolss]
set -euo pipefail
B="${1:-build/release/monolss}"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
"$B" synth scenes --out "$T/root" --frames 400 --sequence 100 --camera 600,600,320,118 --size 640x240 --seed 11 >/dev/null
"$B" synth predictions --kitti-root "$T/root" --split trainval --out "$T/pred" --seed 2 >/dev/null
echo "| ground plane | Car AP3D R40 mod. before -> refined | BEV mod. | depth MAE 20-40 m | not converged | ms per image |"
echo "|---|---|---|---|---|---|"
for mode in "per image:" "per video:--sequence" "per 30 frames:--sequence --window 30" "per 10 frames:--sequence --window 10"; do
  out="$("$B" refine-eval --kitti-root "$T/root" --split trainval --det-dir "$T/pred" --classes Car --threads 2 ${mode#*:})"
  ap3d="$(echo "$out" | awk '$1=="3d"{print $3" -> "$6}')"
  bev="$(echo "$out" | awk '$1=="bev"{print $3" -> "$6}')"
  mae="$(echo "$out" | awk '$1=="20-40"{print $4" -> "$5}')"
  nc="$(echo "$out" | sed -n 's/.* \([0-9]*\) not converged.*/\1/p')"
  ms="$(echo "$out" | sed -n 's/.*; \([0-9.]*\) ms per image.*/\1/p')"
  echo "| ${mode%%:*} | $ap3d | $bev | $mae | $nc | $ms |"
done
