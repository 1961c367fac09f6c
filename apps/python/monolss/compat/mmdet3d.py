"""A drop-in for mmdetection3d's kitti_eval (mmdet3d.evaluation.functional.kitti_eval): the same
arguments (eval_types), result string and ret_dict ('KITTI/Car_3D_AP11_easy_strict', ...,
'KITTI/Overall_3D_AP40_moderate'), with the official devkit's numbers.

    from monolss.compat.mmdet3d import kitti_eval
    result_str, ret_dict = kitti_eval(gt_annos, dt_annos, ["Car", "Pedestrian", "Cyclist"])

kitti_eval_coco_style is not provided: mmdetection3d's own raises a TypeError on every call
(its do_coco_style_eval passes compute_aos where do_eval takes eval_types), so no caller depends
on its output.
"""
from typing import Dict, Sequence, Tuple

import numpy as np

from .._monolss import Error
from ._devkit_numbers import DIFFICULTIES, Annotations, Classes, BothOverlapSets, class_names, field, metric_rows

__all__ = ["kitti_eval"]

_CLASSES = {0: "Car", 1: "Pedestrian", 2: "Cyclist", 3: "Van", 4: "Person_sitting"}
_TYPES = ("bbox", "bev", "3d", "aos")


def _compute_aos(gt_annos, dt_annos):
    # mmdetection3d's rule: some detection has alpha != -10, and the first ground-truth frame whose
    # first alpha is not -10 exists (frames without objects are skipped here; there it raises).
    predicted = any(np.any(field(anno, "alpha") != -10) for anno in dt_annos)
    labelled = any(len(field(anno, "alpha")) and field(anno, "alpha")[0] != -10 for anno in gt_annos)
    return predicted and labelled


def kitti_eval(gt_annos: Annotations, dt_annos: Annotations, current_classes: Classes,
               eval_types: Sequence[str] = ["bbox", "bev", "3d"]) -> Tuple[str, Dict[str, float]]:
    """(result_str, ret_dict) as mmdetection3d's kitti_eval returns them, with the devkit's numbers.

    gt_annos, dt_annos: one dict per frame in kitti_common's layout (dimensions l, h, w).
    current_classes: names or numbers (0 Car, 1 Pedestrian, 2 Cyclist, 3 Van, 4 Person_sitting).
    eval_types: any of 'bbox', 'bev', '3d', 'aos' ('aos' needs 'bbox'). AOS is added, as there, when
    some detection has alpha != -10 and the ground truth has alphas; every alpha then counts as an
    angle (the devkit computes no AOS when any alpha is -10). Unlike there, eval_types is not changed.
    ret_dict: np.float64 APs, 'KITTI/<class>_<3D|BEV|2D>_AP<11|40>_<difficulty>_<strict|loose>' and,
    with more than one class, the class means 'KITTI/Overall_<3D|BEV|2D>_AP<11|40>_<difficulty>'
    (strict overlaps). A class without detections or ground truth counts 0.
    """
    types = list(eval_types)
    if not types:
        raise Error("eval_types: must contain at least one evaluation type")
    for t in types:
        if t not in _TYPES:
            raise Error(f"eval_types: unknown type {t!r} (known: 'bbox', 'bev', '3d', 'aos')")
    if "aos" in types and "bbox" not in types:
        raise Error("eval_types: 'aos' needs 'bbox'")
    names = class_names(current_classes, _CLASSES, "mmdetection3d's kitti_eval")
    compute_aos = _compute_aos(gt_annos, dt_annos)
    sets = BothOverlapSets(gt_annos, dt_annos, names, compute_aos or "aos" in types)
    result = ""
    ret_dict = {}
    for points in (11, 40):
        ap = {t: sets.ap(t, points) for t in ("bbox", "bev", "3d") if t in types}
        if compute_aos:
            ap["aos"] = sets.ap("aos", points)
        tag = f"AP{points}"
        result += f"\n----------- {tag} Results ------------\n\n"
        for j, name in enumerate(names):
            for i in range(2):
                result += f"{name} {tag}@" + "{:.2f}, {:.2f}, {:.2f}:\n".format(*sets.min_overlaps(name, i))
                result += metric_rows({t: v[j, :, i] for t, v in ap.items()}, tag)
                for d, difficulty in enumerate(DIFFICULTIES):
                    postfix = f"{difficulty}_{'strict' if i == 0 else 'loose'}"
                    for t, key in (("3d", "3D"), ("bev", "BEV"), ("bbox", "2D")):
                        if t in ap:
                            ret_dict[f"KITTI/{name}_{key}_{tag}_{postfix}"] = ap[t][j, d, i]
        if len(names) > 1:
            means = {t: v.mean(axis=0) for t, v in ap.items()}
            result += "\nOverall {}@{}, {}, {}:\n".format(tag, *DIFFICULTIES)
            result += metric_rows({t: v[:, 0] for t, v in means.items()}, tag)
            for d, difficulty in enumerate(DIFFICULTIES):
                for t, key in (("3d", "3D"), ("bev", "BEV"), ("bbox", "2D")):
                    if t in means:
                        ret_dict[f"KITTI/Overall_{key}_{tag}_{difficulty}"] = means[t][d, 0]
    return result, ret_dict

