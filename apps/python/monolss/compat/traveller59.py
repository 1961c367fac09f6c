"""A drop-in for the standalone kitti-object-eval-python (github traveller59/kitti-object-eval-python):
get_official_eval_result and get_coco_eval_result return its result string, R11 with 2 decimals,
with the official devkit's numbers.

    from monolss.compat.traveller59 import get_official_eval_result
    print(get_official_eval_result(gt_annos, dt_annos, 0))

Its classes 5 'car', 6 'tractor' and 7 'trailer' (not KITTI's) and its lidar-frame options
(z_axis=2, z_center other than 1.0) are refused: the devkit evaluates KITTI's camera frame.
"""
from typing import Sequence

import numpy as np

from .._monolss import Error, evaluate_frames
from ._devkit_numbers import METRICS, Annotations, Classes, BothOverlapSets, class_names, devkit_aps, first_alpha_is_valid, metric_rows

__all__ = ["get_official_eval_result", "get_coco_eval_result"]

_CLASSES = {0: "Car", 1: "Pedestrian", 2: "Cyclist", 3: "Van", 4: "Person_sitting"}
_NOT_KITTI = {5: "car", 6: "tractor", 7: "trailer"}
_TWO_DECIMALS = dict.fromkeys(METRICS, 2)
_COCO_RANGES = {"Car": (0.5, 0.95), "Pedestrian": (0.25, 0.7), "Cyclist": (0.25, 0.7), "Van": (0.5, 0.95),
                "Person_sitting": (0.25, 0.7)}


def _names(current_classes):
    listed = current_classes if isinstance(current_classes, (list, tuple)) else [current_classes]
    for c in listed:
        if (isinstance(c, (int, np.integer)) and int(c) in _NOT_KITTI) or (isinstance(c, str) and c in _NOT_KITTI.values()):
            raise Error(f"current_classes: {c!r} is not a KITTI class; the devkit evaluates Car, Pedestrian, Cyclist, "
                        "Van and Person_sitting")
    return class_names(current_classes, _CLASSES, "kitti-object-eval-python")


def _check_frame(z_axis, z_center):
    if z_axis != 1:
        raise Error(f"z_axis={z_axis!r}: only 1 (KITTI's camera frame, y pointing down) is supported; the devkit "
                    "evaluates boxes in the camera frame")
    if z_center != 1.0:
        raise Error(f"z_center={z_center!r}: only 1.0 (locations at the bottom of the box, as KITTI's labels) is "
                    "supported")


def _difficulties(difficultys):
    try:
        listed = [int(d) for d in difficultys]
    except TypeError:
        raise Error(f"difficultys: expected a list of 0 (easy), 1 (moderate), 2 (hard), got {difficultys!r}") from None
    if not listed or any(d not in (0, 1, 2) for d in listed):
        raise Error(f"difficultys: expected a list of 0 (easy), 1 (moderate), 2 (hard), got {difficultys!r}")
    return listed


def get_official_eval_result(gt_annos: Annotations, dt_annos: Annotations, current_classes: Classes,
                             difficultys: Sequence[int] = [0, 1, 2], z_axis: int = 1, z_center: float = 1.0) -> str:
    """The result string of kitti-object-eval-python, with the devkit's numbers: per class and overlap
    set, 'bbox', 'bev', '3d' (and 'aos' when computed) R11 APs of the difficulties in difficultys.

    gt_annos, dt_annos: one dict per frame as its kitti_common.get_label_annos builds them (dimensions l, h, w).
    current_classes: names or numbers (0 Car, 1 Pedestrian, 2 Cyclist, 3 Van, 4 Person_sitting).
    difficultys: which of 0 (easy), 1 (moderate), 2 (hard), in the order to print them.
    z_axis, z_center: 1 and 1.0 (KITTI's camera frame) only.
    AOS is computed when the first frame with detections has alpha != -10 first, every alpha then
    counted as an angle, as the original does (the devkit computes none when any alpha is -10).
    """
    _check_frame(z_axis, z_center)
    difficulties = _difficulties(difficultys)
    names = _names(current_classes)
    compute_aos = first_alpha_is_valid(dt_annos)
    sets = BothOverlapSets(gt_annos, dt_annos, names, compute_aos)
    shown = ("bbox", "bev", "3d") + (("aos",) if compute_aos else ())
    ap = {metric: sets.ap(metric, 11) for metric in shown}
    result = ""
    for j, name in enumerate(names):
        for i in range(2):
            result += f"{name} AP(Average Precision)@" + "{:.2f}, {:.2f}, {:.2f}:\n".format(*sets.min_overlaps(name, i))
            result += metric_rows({metric: ap[metric][j, difficulties, i] for metric in shown}, "AP", _TWO_DECIMALS)
    return result


def get_coco_eval_result(gt_annos: Annotations, dt_annos: Annotations, current_classes: Classes, z_axis: int = 1,
                         z_center: float = 1.0) -> str:
    """The COCO-style result string of kitti-object-eval-python: per class the R11 APs averaged over
    10 minimum overlaps (Car and Van 0.5:0.05:0.95, the others 0.25:0.05:0.7), every metric at the same
    overlap, with the devkit's numbers at each."""
    _check_frame(z_axis, z_center)
    names = _names(current_classes)
    compute_aos = first_alpha_is_valid(dt_annos)
    thresholds = {name: np.linspace(*_COCO_RANGES[name], 10) for name in names}
    shown = ("bbox", "bev", "3d") + (("aos",) if compute_aos else ())
    sums = {metric: np.zeros((len(names), 3)) for metric in shown}
    for k in range(10):
        r = evaluate_frames(gt_annos, dt_annos, dimensions="lhw", classes=names,
                            overlaps={name: (t[k],) * 3 for name, t in thresholds.items()},
                            aos_despite_invalid_alpha=compute_aos)
        for j, name in enumerate(names):
            for metric in shown:
                sums[metric][j] += devkit_aps(r, name, metric, 11)
    result = ""
    for j, name in enumerate(names):
        low, high = _COCO_RANGES[name]
        result += f"{name} coco AP@{low:.2f}:{(high - low) / 9:.2f}:{high:.2f}:\n"
        result += metric_rows({metric: sums[metric][j] / 10 for metric in shown}, "AP", _TWO_DECIMALS)
    return result
