"""A drop-in for kitti-object-eval-python's get_official_eval_result as OpenPCDet (and MonoDLE,
GUPNet, MonoLSS, ... which copy it) ships it: the same arguments, result string, ret_dict keys
in the same order and np.float64 values, with the official devkit's numbers (docs/python.md lists
where the two evaluators' numbers differ).

    from monolss.compat.kitti_object_eval_python import get_official_eval_result
    result_str, ret_dict = get_official_eval_result(gt_annos, dt_annos, ["Car", "Pedestrian", "Cyclist"])

get_coco_eval_result is not provided: OpenPCDet's own raises on every call (its do_coco_style_eval
unpacks four of do_eval's eight results), so no caller depends on its output. traveller59's module
has one.
"""
from typing import Any, Dict, Optional, Tuple

from ._devkit_numbers import (Annotations, Classes, DIFFICULTIES, KITTI_CLASSES, BothOverlapSets, class_names, first_alpha_is_valid,
                              metric_rows)

__all__ = ["get_official_eval_result"]


def get_official_eval_result(gt_annos: Annotations, dt_annos: Annotations, current_classes: Classes,
                             PR_detail_dict: Optional[Dict[str, Any]] = None) -> Tuple[str, Dict[str, Any]]:
    """(result_str, ret_dict) as OpenPCDet's kitti_object_eval_python returns them, with the devkit's numbers.

    gt_annos, dt_annos: one dict per frame as kitti_common.get_label_annos builds them (name, truncated,
    occluded, alpha, bbox (N,4), dimensions (N,3) in l, h, w order, location (N,3), rotation_y (N,), and
    score in dt_annos).
    current_classes: names or numbers (0 Car, 1 Pedestrian, 2 Cyclist, 3 Van, 4 Person_sitting, 5 Truck).
    ret_dict: per class the R40 APs of the first overlap set, '<class>_aos/<difficulty>_R40' (when AOS is
    computed), then '_3d/', '_bev/' and '_image/'. A class without detections or without ground truth
    has 0.0 (the devkit evaluates nothing there).
    AOS is computed, as in the original, when the first frame with detections has alpha != -10 first;
    then every alpha counts as an angle, -10 included. (The devkit instead computes no AOS when any
    detection has alpha == -10.)
    PR_detail_dict, when given, receives the 41-point curves per metric ('bbox', 'aos' when computed,
    'bev', '3d'): arrays [num_class, 3 difficulties, 2 overlap sets, 41].
    """
    names = class_names(current_classes, KITTI_CLASSES, "kitti_object_eval_python")
    compute_aos = first_alpha_is_valid(dt_annos)
    sets = BothOverlapSets(gt_annos, dt_annos, names, compute_aos)
    ap11 = {metric: sets.ap(metric, 11) for metric in ("bbox", "bev", "3d", "aos")}
    ap40 = {metric: sets.ap(metric, 40) for metric in ("bbox", "bev", "3d", "aos")}

    shown = ("bbox", "bev", "3d") + (("aos",) if compute_aos else ())

    def rows(ap, j, i):
        return metric_rows({metric: ap[metric][j, :, i] for metric in shown}, "AP")

    result = ""
    ret_dict = {}
    for j, name in enumerate(names):
        for i in range(2):
            overlaps = "{:.2f}, {:.2f}, {:.2f}".format(*sets.min_overlaps(name, i))
            result += f"{name} AP@{overlaps}:\n" + rows(ap11, j, i)
            result += f"{name} AP_R40@{overlaps}:\n" + rows(ap40, j, i)
            if i == 0:
                for metric, key in ((("aos", "aos"),) if compute_aos else ()) + (("3d", "3d"), ("bev", "bev"),
                                                                                   ("bbox", "image")):
                    for d, difficulty in enumerate(DIFFICULTIES):
                        ret_dict[f"{name}_{key}/{difficulty}_R40"] = ap40[metric][j, d, 0]
    if PR_detail_dict is not None:
        for metric in ("bbox", "aos", "bev", "3d"):
            if metric != "aos" or compute_aos:
                PR_detail_dict[metric] = sets.curves(metric)
    return result, ret_dict
