#!/usr/bin/python3
"""The detections of `monolss detect` against the official MonoLSS code's on real KITTI frames,
by default the ones no parity fixture holds.

  /usr/bin/python3 bench/official_parity.py --official DIR --weights CHECKPOINT --kitti-root ROOT
                                   [--frames 000000,000003,000005] [--thresholds 0,0.065]
                                   [--monolss build/release/monolss] [--convolutions auto]
                                   [--winograd-isa avx512]

DIR is a checkout of github.com/Traffic-X/MonoLSS (read, never copied here); ROOT has image_2/
and calib/. For each frame and threshold the official tester's steps run (official_model.py),
then `monolss detect` on the same image and calibration. Each official detection is paired with
ours of its class and nearest 2D box; the fields are compared at the precision of the KITTI
files `monolss detect` writes (2 decimals, the score 4): a field may differ by at most its last
digit's rounding step plus 1e-3 (2e-5 for the score). Prints the largest difference of each
field and exits 1 on any miss. Needs what official_model.py needs.
"""
import argparse
import os
import subprocess
import sys
import tempfile

from official_model import CLASS_NAMES, Official  # first: it says which Debian package is missing, if one is

import numpy as np

FIELDS = ['alpha', 'x1', 'y1', 'x2', 'y2', 'h', 'w', 'l', 'x', 'y', 'z', 'ry', 'score']


def ours(monolss, weights, image, calib, threshold, convolutions, isa):
    """`monolss detect`'s rows for one image: (class name, the 13 numbers of FIELDS)."""
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([monolss, 'detect', '--weights', weights, '--image', image, '--calib', calib, '--out', out,
                        '--threshold', str(threshold), '--convolutions', convolutions, '--winograd-isa', isa],
                       check=True, stdout=subprocess.DEVNULL)
        name = os.path.splitext(os.path.basename(image))[0] + '.txt'
        with open(os.path.join(out, name)) as f:
            rows = [line.split() for line in f if line.strip()]
    # KITTI: type truncated occluded alpha x1 y1 x2 y2 h w l x y z ry score
    return [(r[0], np.array([float(v) for v in r[3:16]])) for r in rows]


def compare(official_rows, our_rows):
    """Largest |difference| per field over paired detections, and the unpaired count."""
    worst = np.zeros(len(FIELDS))
    step = np.array([0.005] * 12 + [0.00005])  # half a last digit
    tolerance = step + np.array([1e-3] * 12 + [2e-5])
    unused = list(range(len(our_rows)))
    misses = 0
    for row in official_rows:
        name, want = CLASS_NAMES[int(row[0])], np.array(row[1:], dtype=np.float64)
        candidates = [i for i in unused if our_rows[i][0] == name]
        if not candidates:
            misses += 1
            continue
        best = min(candidates, key=lambda i: np.abs(our_rows[i][1][1:5] - want[1:5]).max())
        diff = np.abs(our_rows[best][1] - want)
        if np.any(diff > tolerance):
            misses += 1
        worst = np.maximum(worst, diff)
        unused.remove(best)
    return worst, misses + len(unused)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--official', required=True, help='a checkout of github.com/Traffic-X/MonoLSS')
    parser.add_argument('--weights', required=True)
    parser.add_argument('--kitti-root', required=True, help='a folder with image_2/ and calib/')
    parser.add_argument('--frames', default='000000,000003,000005')
    parser.add_argument('--thresholds', default='0,0.065')
    parser.add_argument('--monolss', default='build/release/monolss')
    parser.add_argument('--convolutions', default='auto')
    parser.add_argument('--winograd-isa', default='avx512',
                        help='the widest path of our kernels: avx2 (with ONEDNN_MAX_CPU_ISA=AVX2 in the environment) '
                             'gives an AVX2 CPU\'s detections on an AVX-512 one')
    parser.add_argument('--threads', type=int, default=2)
    args = parser.parse_args()

    official = Official(args.official, args.weights, args.threads)
    failed = False
    for frame_id in args.frames.split(','):
        image = os.path.join(args.kitti_root, 'image_2', frame_id + '.png')
        calib = os.path.join(args.kitti_root, 'calib', frame_id + '.txt')
        frame = official.frame(image, calib)
        for threshold in (float(t) for t in args.thresholds.split(',')):
            want = official.detect(frame, threshold)
            got = ours(args.monolss, args.weights, image, calib, threshold, args.convolutions, args.winograd_isa)
            worst, misses = compare(want, got)
            print(f'{frame_id} threshold {threshold:g}: official {len(want)}, monolss {len(got)}, '
                  f'{misses} outside the tolerance; largest differences: ' +
                  ' '.join(f'{name} {value:.2g}' for name, value in zip(FIELDS, worst)))
            failed |= misses > 0 or len(want) != len(got)
    sys.exit(1 if failed else 0)


if __name__ == '__main__':
    main()
