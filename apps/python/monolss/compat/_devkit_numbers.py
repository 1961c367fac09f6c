"""What the drop-ins share: the KITTI devkit's numbers for both overlap sets of the Python
evaluators, as the arrays those evaluators compute ([class, difficulty, overlap set] of
np.float64), and their rules for class names and for when AOS is computed."""
from typing import Any, Mapping, Sequence, Union

import numpy as np

from .._monolss import Error, evaluate_frames

# What the clients pass: one dict of arrays per frame (kitti_common.get_label_annos), and classes
# by name or number, one or several.
Annotations = Sequence[Mapping[str, Any]]
Classes = Union[str, int, Sequence[Union[str, int]]]

DIFFICULTIES = ("easy", "moderate", "hard")
# The Python evaluators' metric names, and monolss's.
METRICS = {"bbox": "2d", "bev": "bev", "3d": "3d", "aos": "aos"}
# What each evaluator's class_to_name table holds.
KITTI_CLASSES = {0: "Car", 1: "Pedestrian", 2: "Cyclist", 3: "Van", 4: "Person_sitting", 5: "Truck"}


def class_names(current_classes, class_to_name, client):
    """current_classes (a name, a number, or a list of them) as names from the client's table."""
    if not isinstance(current_classes, (list, tuple)):
        current_classes = [current_classes]
    known = ", ".join(f"{number} {name}" for number, name in class_to_name.items())
    names = []
    for c in current_classes:
        if isinstance(c, (str, np.str_)):
            if str(c) not in class_to_name.values():
                raise Error(f"current_classes: {client} has no class {str(c)!r} (it has {known}; names are "
                            "case-sensitive)")
            names.append(str(c))
        elif isinstance(c, (int, np.integer)) and not isinstance(c, bool):
            if int(c) not in class_to_name:
                raise Error(f"current_classes: {client} has no class number {int(c)} (it has {known})")
            names.append(class_to_name[int(c)])
        else:
            raise TypeError(f"current_classes: expected class names or numbers, got {c!r}")
    return names


def devkit_aps(result, name, metric, points):
    """[easy, moderate, hard] APs of an EvalResult in percent at 11 or 40 points, 0 where the devkit
    evaluates nothing (no detection of the class) or the class has no ground truth, as the Python
    evaluators give it."""
    ours = METRICS[metric]
    if not result.evaluated(name, ours):
        return [0.0] * 3
    num_gt = result.num_gt(name)
    return [result.ap(name, ours, d, points) if num_gt[d] > 0 else 0.0 for d in range(3)]


# The row labels and the decimals of the Python evaluators' result strings.
_ROW_LABELS = {"bbox": "bbox", "bev": "bev ", "3d": "3d  ", "aos": "aos "}
DECIMALS = {"bbox": 4, "bev": 4, "3d": 4, "aos": 2}


def metric_rows(values, tag, decimals=DECIMALS):
    """'bbox AP:89.8302, 88.5676, 80.1174\\n' and so on for the metrics in values ({metric: numbers}),
    in the order bbox, bev, 3d, aos; tag is 'AP', 'AP11', ..."""
    return "".join(f"{_ROW_LABELS[m]} {tag}:" + ", ".join(f"{v:.{decimals[m]}f}" for v in values[m]) + "\n"
                   for m in ("bbox", "bev", "3d", "aos") if m in values)


def first_alpha_is_valid(dt_annos):
    """kitti-object-eval-python's rule for computing AOS: the first frame with detections has an
    alpha other than -10 first. (The devkit's rule: no detection at all has alpha == -10.)"""
    for anno in dt_annos:
        alpha = field(anno, "alpha")
        if len(alpha) != 0:
            return bool(alpha[0] != -10)
    return False


def field(anno, key):
    if not isinstance(anno, dict):
        raise Error(f"annotations: expected one dict per frame, got {type(anno).__name__}")
    if key not in anno:
        raise Error(f"annotations: a frame has no {key!r} (kitti_common.get_label_anno's keys are name, truncated, "
                    "occluded, alpha, bbox, dimensions, location, rotation_y, score)")
    return np.asarray(anno[key])


class BothOverlapSets:
    """The devkit's evaluation of annotations in kitti_common's layout (dimensions l, h, w) at
    the Python evaluators' two overlap sets: [0] 0.7/0.5/0.5 and [1] BEV and 3D at 0.5/0.25/0.25.
    compute_aos: AOS as they compute it once decided, every alpha taken as an angle."""

    def __init__(self, gt_annos, dt_annos, names, compute_aos):
        if len(gt_annos) != len(dt_annos):
            raise Error(f"gt_annos and dt_annos must hold the same number of frames ({len(gt_annos)} and "
                        f"{len(dt_annos)})")
        self.names = names
        self.results = [evaluate_frames(gt_annos, dt_annos, dimensions="lhw", classes=names, overlaps=overlaps,
                                        aos_despite_invalid_alpha=compute_aos)
                        for overlaps in ("official", "loose")]
        self._min_overlaps = [r.as_dict()["results"] for r in self.results]

    def min_overlaps(self, name, overlap_set):
        """(2d, bev, 3d) minimum overlaps of a class in a set."""
        o = self._min_overlaps[overlap_set][name]["min_overlap"]
        return o["2d"], o["bev"], o["3d"]

    def ap(self, metric, points):
        """np.float64 array [class, difficulty, overlap set] of devkit_aps."""
        ap = np.zeros((len(self.names), 3, 2), dtype=np.float64)
        for j, name in enumerate(self.names):
            for s, r in enumerate(self.results):
                ap[j, :, s] = devkit_aps(r, name, metric, points)
        return ap

    def curves(self, metric):
        """np.float64 array [class, difficulty, overlap set, 41]: the precision (or orientation
        similarity) at the 41 score thresholds, as PR_detail_dict receives it."""
        curves = np.zeros((len(self.names), 3, 2, 41), dtype=np.float64)
        for j, name in enumerate(self.names):
            for s, r in enumerate(self.results):
                curves[j, :, s] = r.curve(name, METRICS[metric])
        return curves
