#!/usr/bin/python3
"""Times the official MonoLSS PyTorch code on CPU, for the ratio against monolss_detect_bench.

  /usr/bin/python3 bench/official_speed.py --official DIR --weights CHECKPOINT --image PNG --calib TXT
                                  [--runs 10] [--threads 2] [--rounds 3]
                                  [--monolss-bench build/release/bench/monolss_detect_bench]
                                  [--monolss-bench-args "--winograd-isa avx2"] [--processes 1]

DIR is a checkout of github.com/Traffic-X/MonoLSS (it is read, never copied here). The image is
preprocessed once as the official tester does (official_model.py); each run then times the
forward with its RoI stage (model(..., mode='test'), K=50), the extraction and the decoding at
threshold 0.2, on --threads threads:
  - eager;
  - torch.jit.trace + torch.jit.freeze + torch.jit.optimize_for_inference of the whole forward
    (K=50 makes its shapes fixed; if tracing fails, of the dense part only, said so).
With --monolss-bench, that program runs right after on the same image and threads, so that both
numbers come from one run on one machine (its "peak RSS" line then includes this Python
process's). With --rounds N the two alternate N times and the ratio of each round is printed,
then their median: the machine's speed drifts between one program and the next. With
--processes P (and --monolss-bench) all that runs in P fresh Python processes one after another
and the median of all their rounds is printed last: the official code's speed differs from one
Python process to the next (traced 0.38-0.44 s on one AVX-512 machine), each process steady over
its rounds. Needs Debian's python3-torch, python3-torchvision, python3-opencv, python3-pil and
python3-numpy (scripts/install-deps --official-bench).
"""
import argparse
import re
import statistics
import subprocess
import sys
import time

from official_model import Official  # first: it says which Debian package is missing, if one is

import torch


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--official', required=True, help='a checkout of github.com/Traffic-X/MonoLSS')
    parser.add_argument('--weights', required=True)
    parser.add_argument('--image', required=True)
    parser.add_argument('--calib', required=True)
    parser.add_argument('--runs', type=int, default=10)
    parser.add_argument('--threads', type=int, default=2)
    parser.add_argument('--rounds', type=int, default=1,
                        help='rounds of the official timing, each followed by the monolss bench')
    parser.add_argument('--monolss-bench', help='monolss_detect_bench, run after with the same image and threads')
    parser.add_argument('--monolss-bench-args', default='',
                        help='more arguments for it, e.g. "--winograd-isa avx2" (with ONEDNN_MAX_CPU_ISA=AVX2 and '
                             'ATEN_CPU_CAPABILITY=avx2 in the environment, an AVX2 CPU played by an AVX-512 one)')
    parser.add_argument('--processes', type=int, default=1,
                        help='run everything in this many fresh Python processes, one after another')
    args = parser.parse_args()
    if args.processes > 1:
        measure_in_processes(args.processes)
        return

    official = Official(args.official, args.weights, args.threads)
    model = official.model
    frame = official.frame(args.image, args.calib)
    inputs, coord_ranges, calibs = frame[:3]

    def detect(forward):
        return official.detect(frame, 0.2, forward)

    def eager(x, c, k):
        return official.forward(x, c, k)

    traced_what = 'the whole forward'
    with torch.no_grad():
        try:
            class Test(torch.nn.Module):
                def __init__(self, m):
                    super().__init__()
                    self.m = m

                def forward(self, x, c, k):
                    return self.m(x, c, k, K=50, mode='test')

            traced = torch.jit.trace(Test(model), (inputs, coord_ranges, calibs), strict=False, check_trace=False)
            optimised = torch.jit.optimize_for_inference(torch.jit.freeze(traced.eval()))
            optimised(inputs, coord_ranges, calibs)

            def fast(x, c, k):
                return optimised(x, c, k)
        except Exception as error:  # data-dependent parts: trace the dense part only
            traced_what = f'the dense part only (the whole forward did not trace: {type(error).__name__})'

            class Dense(torch.nn.Module):
                def __init__(self, m):
                    super().__init__()
                    self.m = m

                def forward(self, x):
                    feat = self.m.feat_up(self.m.backbone(x)[self.m.first_level:])
                    return feat, self.m.heatmap(feat), self.m.offset_2d(feat), self.m.size_2d(feat)

            dense = torch.jit.optimize_for_inference(torch.jit.freeze(torch.jit.trace(Dense(model).eval(), inputs)))
            from lib.helpers.decode_helper import _nms, _topk

            def fast(x, c, k):
                feat, heatmap, offset_2d, size_2d = dense(x)
                ret = {'heatmap': heatmap, 'offset_2d': offset_2d, 'size_2d': size_2d}
                inds, cls_ids = _topk(_nms(torch.clamp(heatmap.sigmoid(), min=1e-4, max=1 - 1e-4)), K=50)[1:3]
                masks = torch.ones(inds.size()).type(torch.uint8)
                ret.update(model.get_roi_feat(feat, inds, masks, ret, k, c, cls_ids))
                return ret

    for _ in range(2):  # warm-up
        detect(eager)
        detect(fast)
    ratios = []
    for round_number in range(1, args.rounds + 1):
        times = {'eager': [], 'traced': []}
        for _ in range(args.runs):  # interleaved
            for name, forward in (('eager', eager), ('traced', fast)):
                start = time.perf_counter()
                detect(forward)
                times[name].append(time.perf_counter() - start)
        print(f'round {round_number}: official MonoLSS, torch {torch.__version__}, {args.threads} threads, '
              f'{args.runs} runs each:')
        print(f'  eager:  median {statistics.median(times["eager"]):.3f} s (min {min(times["eager"]):.3f})')
        print(f'  trace + freeze + optimize_for_inference of {traced_what}: '
              f'median {statistics.median(times["traced"]):.3f} s (min {min(times["traced"]):.3f})')
        best = min(statistics.median(times['eager']), statistics.median(times['traced']))
        print(f'  the official code at its best: {best:.3f} s per image')
        if args.monolss_bench:
            sys.stdout.flush()
            bench = subprocess.run([args.monolss_bench, '--weights', args.weights, '--image', args.image, '--calib',
                                    args.calib, '--runs', str(args.runs), '--threads', str(args.threads)]
                                   + args.monolss_bench_args.split(),
                                   check=True, capture_output=True, text=True).stdout
            print(bench, end='')
            ours = float(re.search(r'detector \(--convolutions auto\):\s+median ([0-9.]+) s', bench).group(1))
            ratios.append(best / ours)
            print(f'  round {round_number}: the official code at its best / monolss: {ratios[-1]:.2f}x')
    if ratios:
        print(f'official at its best / monolss, median of {len(ratios)} rounds: {statistics.median(ratios):.2f}x '
              f'(rounds: {", ".join(f"{r:.2f}" for r in ratios)})')


def measure_in_processes(processes):
    """This script with the same arguments in fresh processes; the median of all their rounds."""
    ratios = []
    for process in range(1, processes + 1):
        print(f'== process {process} of {processes}', flush=True)
        # Its standard error passes through: a process that fails says why, and this one stops.
        child = subprocess.run([sys.executable, __file__] + sys.argv[1:] + ['--processes', '1'],
                               stdout=subprocess.PIPE, text=True)
        out = child.stdout
        print(out, end='', flush=True)
        if child.returncode != 0:
            sys.exit(child.returncode)
        rounds = re.search(r'\(rounds: ([0-9., ]+)\)', out)
        if rounds:
            ratios += [float(r) for r in rounds.group(1).split(', ')]
    if ratios:
        print(f'official at its best / monolss, median of {len(ratios)} rounds in {processes} processes: '
              f'{statistics.median(ratios):.2f}x (min {min(ratios):.2f}, max {max(ratios):.2f})')


if __name__ == '__main__':
    main()
