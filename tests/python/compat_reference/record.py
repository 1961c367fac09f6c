#!/usr/bin/env python3
"""Records what the original Python KITTI evaluators return, for tests/python/test_compat.py to
compare monolss.compat's drop-ins with, key by key and line by line.

The originals are read from checkouts given on the command line; their code never enters this
repository. They need numba and scipy (Debian: python3-numba, python3-scipy). Their rotated-box
overlap kernel's device function runs in numba's CUDA simulator (turned on here), pair by pair.

    tests/python/compat_reference/record.py --openpcdet OpenPCDet --mmdet3d mmdetection3d \\
        --traveller59 kitti-object-eval-python --kitti ../shared/kitti \\
        --out tests/python/compat_reference/reference.json

The annotations are built as the clients build them, with OpenPCDet's kitti_common.get_label_annos.
"""
import argparse
import importlib
import json
import os
import sys
import time
import types

import numpy as np

# The cases (also read by the test): the first FRAMES frames of val_dev, ground truth against the
# MonoDLE predictions (Car only), evaluated for OpenPCDet's default classes.
FRAMES = 120
CLASSES = ["Car", "Pedestrian", "Cyclist"]
# In "invalid_alpha", this detection (frame index, detection index) gets alpha = -10: not the first
# frame's, so the originals still compute AOS.
INVALID_ALPHA = (5, 0)


def on_the_cpu(rotate_iou):
    """rotate_iou.rotate_iou_gpu_eval with its kernel's own per-pair device function called in a
    loop: iou[n, k] = devRotateIoUEval(query_boxes[k], boxes[n]), as the kernel stores it. (The
    simulator's launch of the kernel itself takes minutes for a few frames.)"""
    from numba.cuda.errors import normalize_kernel_dimensions
    from numba.cuda.simulator.kernel import _push_kernel_context
    from numba.cuda.simulator.kernelapi import FakeCUDAModule

    def rotate_iou_gpu_eval(boxes, query_boxes, criterion=-1, device_id=0):
        b, q = boxes.astype(np.float32), query_boxes.astype(np.float32)
        iou = np.zeros((len(b), len(q)), dtype=np.float32)
        # One simulated thread: what the device function's cuda.local arrays need.
        with _push_kernel_context(FakeCUDAModule(*normalize_kernel_dimensions(1, 1), 0)):
            for n in range(len(b)):
                for k in range(len(q)):
                    iou[n, k] = rotate_iou.devRotateIoUEval(q[k], b[n], criterion)
        return iou.astype(boxes.dtype)
    rotate_iou.rotate_iou_gpu_eval = rotate_iou_gpu_eval
    return rotate_iou_gpu_eval


def load_package(name, folder):
    """Imports folder/eval.py as NAME.eval without running the folder's __init__.py (which may pull
    in the whole framework), its rotate_iou on the CPU."""
    package = types.ModuleType(name)
    package.__path__ = [folder]
    sys.modules[name] = package
    on_the_cpu(importlib.import_module(name + ".rotate_iou"))
    return importlib.import_module(name + ".eval")


def annotations(kitti_common, kitti, ids):
    gt = kitti_common.get_label_annos(os.path.join(kitti, "training", "label_2"), ids)
    dt = kitti_common.get_label_annos(os.path.join(kitti, "predictions", "monodle_val_dev", "data"), ids)
    return gt, dt


def as_pairs(ret_dict):
    return [[key, float(value), type(value).__name__] for key, value in ret_dict.items()]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--openpcdet", required=True, help="an OpenPCDet checkout")
    parser.add_argument("--mmdet3d", required=True, help="an mmdetection3d checkout")
    parser.add_argument("--traveller59", required=True, help="a traveller59/kitti-object-eval-python checkout")
    parser.add_argument("--kitti", required=True, help="the KITTI root (training/label_2, ImageSets, predictions)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.environ.setdefault("NUMBA_ENABLE_CUDASIM", "1")

    openpcdet_dir = os.path.join(args.openpcdet, "pcdet", "datasets", "kitti", "kitti_object_eval_python")
    openpcdet = load_package("openpcdet_eval", openpcdet_dir)
    # kitti_common imports scikit-image for image sizes, which get_label_annos does not use.
    if "skimage" not in sys.modules:
        skimage = types.ModuleType("skimage")
        skimage.io = types.ModuleType("skimage.io")
        sys.modules["skimage"], sys.modules["skimage.io"] = skimage, skimage.io
    kitti_common = importlib.import_module("openpcdet_eval.kitti_common")
    mmdet3d = load_package("mmdet3d_eval",
                           os.path.join(args.mmdet3d, "mmdet3d", "evaluation", "functional", "kitti_utils"))
    # traveller59's eval.py takes its overlap kernel from SECOND; its own rotate_iou.py is that kernel.
    traveller59_package = types.ModuleType("traveller59_eval")
    traveller59_package.__path__ = [args.traveller59]
    sys.modules["traveller59_eval"] = traveller59_package
    nms_gpu = types.ModuleType("second.core.non_max_suppression.nms_gpu")
    nms_gpu.rotate_iou_gpu_eval = on_the_cpu(importlib.import_module("traveller59_eval.rotate_iou"))
    for name in ("second", "second.core", "second.core.non_max_suppression"):
        sys.modules[name] = types.ModuleType(name)
    sys.modules["second.core.non_max_suppression.nms_gpu"] = nms_gpu
    traveller59 = importlib.import_module("traveller59_eval.eval")

    with open(os.path.join(args.kitti, "ImageSets", "val_dev.txt")) as f:
        ids = [int(line) for line in f.read().split()][:FRAMES]
    reference = {"frames": ids, "classes": CLASSES, "invalid_alpha": INVALID_ALPHA, "cases": {}}
    for case in ("car_only", "invalid_alpha"):
        started = time.time()
        gt, dt = annotations(kitti_common, args.kitti, ids)
        if case == "invalid_alpha":
            dt[INVALID_ALPHA[0]]["alpha"][INVALID_ALPHA[1]] = -10
        pr_detail = {}
        text, ret = openpcdet.get_official_eval_result(gt, dt, CLASSES, PR_detail_dict=pr_detail)
        record = {"openpcdet": {"result": text, "ret_dict": as_pairs(ret),
                                "pr_detail": {k: list(v.shape) for k, v in pr_detail.items()}}}
        gt, dt = annotations(kitti_common, args.kitti, ids)
        if case == "invalid_alpha":
            dt[INVALID_ALPHA[0]]["alpha"][INVALID_ALPHA[1]] = -10
        text, ret = mmdet3d.kitti_eval(gt, dt, CLASSES, eval_types=["bbox", "bev", "3d"])
        record["mmdet3d"] = {"result": text, "ret_dict": as_pairs(ret)}
        record["traveller59"] = {"result": traveller59.get_official_eval_result(gt, dt, [0, 1, 2]),
                                 "result_moderate": traveller59.get_official_eval_result(gt, dt, [0], difficultys=[1])}
        # (Not its get_coco_eval_result: it raises a TypeError with numpy >= 1.18, as OpenPCDet's and
        # mmdetection3d's COCO-style functions raise on every call.)
        reference["cases"][case] = record
        print(f"{case}: {time.time() - started:.0f} s", file=sys.stderr)
    # Complete or not at all: a stopped run leaves the earlier recording as it was.
    with open(args.out + ".tmp", "w") as f:
        json.dump(reference, f, indent=1)
        f.write("\n")
    os.replace(args.out + ".tmp", args.out)


if __name__ == "__main__":
    main()
