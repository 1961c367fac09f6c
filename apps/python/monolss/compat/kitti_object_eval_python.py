"""A drop-in for kitti-object-eval-python's get_official_eval_result (as vendored by OpenPCDet,
mmdetection3d, MonoDLE, GUPNet, MonoLSS, ...): the same arguments, result string and ret_dict keys,
with the official devkit's numbers (docs/python.md lists where the two disagree).

    from monolss.compat.kitti_object_eval_python import get_official_eval_result
    result_str, ret_dict = get_official_eval_result(gt_annos, dt_annos, ["Car", "Pedestrian"])
"""
from .._monolss import evaluate_frames

_CLASS_TO_NAME = {0: "Car", 1: "Pedestrian", 2: "Cyclist", 3: "Van", 4: "Person_sitting", 5: "Truck"}
_NAME_TO_CLASS = {name: number for number, name in _CLASS_TO_NAME.items()}
_DIFFICULTIES = ("easy", "moderate", "hard")


def _class_names(current_classes):
    if not isinstance(current_classes, (list, tuple)):
        current_classes = [current_classes]
    names = []
    for c in current_classes:
        if isinstance(c, str):
            if c not in _NAME_TO_CLASS:
                raise ValueError(f"current_classes: unknown class {c!r} (known: {', '.join(_NAME_TO_CLASS)})")
            names.append(c)
        else:
            if int(c) not in _CLASS_TO_NAME:
                raise ValueError(f"current_classes: unknown class number {c!r} (0..5)")
            names.append(_CLASS_TO_NAME[int(c)])
    return names


def _aos_computed(dt_annos):
    # As kitti-object-eval-python decides it: the first frame with detections has alpha != -10.
    for anno in dt_annos:
        if len(anno["alpha"]) != 0:
            return anno["alpha"][0] != -10
    return False


def get_official_eval_result(gt_annos, dt_annos, current_classes, PR_detail_dict=None):
    """(result_str, ret_dict) as kitti-object-eval-python returns them, with the devkit's numbers.

    gt_annos, dt_annos: one dict per frame (name, truncated, occluded, alpha, bbox (N,4),
    dimensions (N,3) in l, h, w order, location (N,3), rotation_y (N,), and score in dt_annos).
    current_classes: names or numbers (0 Car, 1 Pedestrian, 2 Cyclist, 3 Van, 4 Person_sitting,
    5 Truck). PR_detail_dict, when given, receives the 41-point curves per metric:
    {'bbox'|'bev'|'3d'|'aos': array [num_class, 3 difficulties, 2 overlap sets, 41]}.
    """
    import numpy as np

    names = _class_names(current_classes)
    compute_aos = _aos_computed(dt_annos)
    results = [evaluate_frames(gt_annos, dt_annos, classes=names, overlaps=o, dimensions="lhw")
               for o in ("official", "loose")]
    # AOS as they decide it, when the devkit's rule (no alpha == -10 at all) computes it too.
    compute_aos = compute_aos and results[0].aos_computed
    metrics = [("bbox", "2d"), ("bev", "bev"), ("3d", "3d")] + ([("aos", "aos")] if compute_aos else [])
    result = ""
    ret_dict = {}

    def values(r, name, metric, points):
        # kitti-object-eval-python gives 0 where the devkit evaluates nothing (no detection of the class).
        if not r.evaluated(name, metric):
            return [0.0] * 3
        return [r.ap(name, metric, d, points) for d in range(3)]

    for name in names:
        for set_index, r in enumerate(results):
            overlaps = r.as_dict()["results"][name]["min_overlap"]
            header = "{:.2f}, {:.2f}, {:.2f}".format(overlaps["2d"], overlaps["bev"], overlaps["3d"])
            for points, tag in ((11, "AP"), (40, "AP_R40")):
                result += f"{name} {tag}@{header}:\n"
                for label, metric in metrics:
                    v = values(r, name, metric, points)
                    digits = 2 if metric == "aos" else 4
                    result += f"{label:<4} AP:{v[0]:.{digits}f}, {v[1]:.{digits}f}, {v[2]:.{digits}f}\n"
            if set_index == 0:
                for label, metric in metrics:
                    key = "image" if label == "bbox" else label
                    for points, suffix in ((11, ""), (40, "_R40")):
                        for d, v in zip(_DIFFICULTIES, values(r, name, metric, points)):
                            ret_dict[f"{name}_{key}/{d}{suffix}"] = v
    if PR_detail_dict is not None:
        for label, metric in metrics:
            PR_detail_dict[label] = np.stack(
                [np.stack([np.stack([r.curve(name, metric)[d] for r in results]) for d in range(3)]) for name in names])
    return result, ret_dict
