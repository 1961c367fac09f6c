#!/bin/bash
# Submission throughput: a synthetic testing set of N (default 200) KITTI-size frames through
# `monolss submit`; prints images/s and the share of the run that is not detection (loading,
# validation, atomic writes, the zip and its check). Target (issue 6): <= 3 %.
#   bench/submit_bench.sh WEIGHTS [N] [THREADS]
set -euo pipefail
weights=$1 frames=${2:-200} threads=${3:-2}
monolss=${MONOLSS:-build/release/monolss}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$monolss" synth scenes --out "$work/root" --frames "$frames" --seed 7 >/dev/null
mv "$work/root/training" "$work/root/testing"
seq -f "%06g" 0 $((frames - 1)) > "$work/root/ImageSets/test.txt"
# The fixture's untrained weights detect nothing at the default threshold; 0.05 makes them
# write the top-50 objects of every image, more lines than a trained model writes.
"$monolss" submit --weights "$weights" --kitti-root "$work/root" --out "$work/s.zip" \
  --threads "$threads" --threshold "${THRESHOLD:-0.05}" 2>/dev/null | grep -E "images|wrote|dropped"
"$monolss" check-submission "$work/s.zip" --split "$work/root/ImageSets/test.txt"
