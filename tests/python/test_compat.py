"""monolss.compat's drop-ins against what the originals return (recorded once from them by
compat_reference/record.py into compat_reference/reference.json): the same result strings line by
line and the same ret_dict keys in the same order, np.float64 values, and the devkit's numbers.
Annotations are built as the clients build them: kitti_common's layout (dimensions l, h, w),
names as np.str_, empty frames as zero-length arrays; the detections float32 as OpenPCDet's."""
import json
import os
import re

import numpy as np
import pytest

import monolss
from monolss.compat import kitti_object_eval_python, mmdet3d, traveller59

SHARED = os.environ.get("MONOLSS_SHARED_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared"))
KITTI = os.path.join(SHARED, "kitti")
LABELS = os.path.join(KITTI, "training", "label_2")
PREDICTIONS = os.path.join(KITTI, "predictions", "monodle_val_dev", "data")
with open(os.path.join(os.path.dirname(__file__), "compat_reference", "reference.json")) as f:
    REFERENCE = json.load(f)
needs_shared = pytest.mark.skipif(not os.path.isdir(KITTI), reason=f"needs the shared KITTI data ({KITTI} is absent)")
NUMBER = re.compile(r"-?\d+\.\d+")


def label_anno(path, dtype=np.float64):
    """A frame as kitti_common.get_label_anno builds it (dimensions l, h, w; score 0 without one)."""
    with open(path) as f:
        rows = [line.split() for line in f if line.strip()]
    anno = {"name": np.array([r[0] for r in rows]),
            "truncated": np.array([float(r[1]) for r in rows], dtype=dtype),
            "occluded": np.array([int(r[2]) for r in rows]),
            "alpha": np.array([float(r[3]) for r in rows], dtype=dtype),
            "bbox": np.array([[float(v) for v in r[4:8]] for r in rows], dtype=dtype).reshape(-1, 4),
            "dimensions": np.array([[float(v) for v in r[8:11]] for r in rows], dtype=dtype).reshape(-1, 3)[:, [2, 0, 1]],
            "location": np.array([[float(v) for v in r[11:14]] for r in rows], dtype=dtype).reshape(-1, 3),
            "rotation_y": np.array([float(r[14]) for r in rows], dtype=dtype)}
    anno["score"] = np.array([float(r[15]) for r in rows], dtype=dtype) if rows and len(rows[0]) == 16 \
        else np.zeros(len(rows), dtype=dtype)
    if not rows:  # as OpenPCDet's prediction template for a frame without detections
        anno = {key: np.zeros(0, dtype=dtype) for key in anno}
        anno["name"] = np.zeros(0, dtype="<U10")
    return anno


def annotations(case, detections_dtype=np.float32):
    ids = ["%06d" % i for i in REFERENCE["frames"]]
    gt = [label_anno(os.path.join(LABELS, i + ".txt")) for i in ids]
    dt = [label_anno(os.path.join(PREDICTIONS, i + ".txt"), detections_dtype) for i in ids]
    if case == "invalid_alpha":
        frame, detection = REFERENCE["invalid_alpha"]
        dt[frame]["alpha"][detection] = -10
    return gt, dt


def devkit(points=40):
    """The devkit's APs for the reference frames, from the files: {(metric, difficulty): AP}."""
    ids = ["%06d" % i for i in REFERENCE["frames"]]
    r = monolss.evaluate(LABELS, PREDICTIONS, split=ids, classes=["Car"])
    return r, {(m, d): r.ap("Car", m, d, points) for m in ("2d", "bev", "3d", "aos") if r.evaluated("Car", m)
               for d in range(3)}


def lines_without_numbers(text):
    return NUMBER.sub("#", text).split("\n")


@needs_shared
@pytest.mark.parametrize("case", ["car_only", "invalid_alpha"])
def test_openpcdet_gives_the_originals_structure_with_the_devkits_numbers(case):
    reference = REFERENCE["cases"][case]["openpcdet"]
    gt, dt = annotations(case)
    pr_detail = {}
    text, ret = kitti_object_eval_python.get_official_eval_result(gt, dt, REFERENCE["classes"], PR_detail_dict=pr_detail)
    assert lines_without_numbers(text) == lines_without_numbers(reference["result"])
    assert list(ret) == [key for key, _, _ in reference["ret_dict"]]
    assert all(type(v) is np.float64 for v in ret.values())
    assert {k: list(v.shape) for k, v in pr_detail.items()} == reference["pr_detail"]
    # The devkit's numbers: Car's from the files; Pedestrian and Cyclist, without detections, 0 as there.
    if case == "car_only":
        _, ap40 = devkit()
        for d, difficulty in enumerate(("easy", "moderate", "hard")):
            assert ret[f"Car_3d/{difficulty}_R40"] == ap40[("3d", d)]
            assert ret[f"Car_bev/{difficulty}_R40"] == ap40[("bev", d)]
            assert ret[f"Car_image/{difficulty}_R40"] == ap40[("2d", d)]
            assert ret[f"Car_aos/{difficulty}_R40"] == ap40[("aos", d)]
    assert all(v == 0 for k, v in ret.items() if not k.startswith("Car_"))
    # The originals' numbers differ from the devkit's by its 6-decimal rounding (2.1e-5 here at most).
    original = {key: value for key, value, _ in reference["ret_dict"]}
    assert max(abs(ret[k] - original[k]) for k in ret) < 1e-3


@needs_shared
def test_an_invalid_alpha_keeps_the_aos_keys_as_the_original_does():
    gt, dt = annotations("invalid_alpha")
    _, ret = kitti_object_eval_python.get_official_eval_result(gt, dt, ["Car"])
    assert "Car_aos/moderate_R40" in ret
    # The devkit would compute no AOS here.
    assert not monolss.evaluate_frames(gt, dt, dimensions="lhw", classes=["Car"]).aos_computed


@needs_shared
@pytest.mark.parametrize("case", ["car_only", "invalid_alpha"])
def test_mmdet3d_gives_the_originals_structure_with_the_devkits_numbers(case):
    reference = REFERENCE["cases"][case]["mmdet3d"]
    gt, dt = annotations(case)
    eval_types = ["bbox", "bev", "3d"]
    text, ret = mmdet3d.kitti_eval(gt, dt, REFERENCE["classes"], eval_types=eval_types)
    assert eval_types == ["bbox", "bev", "3d"]  # not changed, as the original changes it
    assert lines_without_numbers(text) == lines_without_numbers(reference["result"])
    assert list(ret) == [key for key, _, _ in reference["ret_dict"]]
    assert all(type(v) is np.float64 for v in ret.values())
    if case == "car_only":
        _, ap11 = devkit(11)
        _, ap40 = devkit(40)
        assert ret["KITTI/Car_3D_AP11_moderate_strict"] == ap11[("3d", 1)]
        assert ret["KITTI/Car_BEV_AP40_hard_strict"] == ap40[("bev", 2)]
        assert ret["KITTI/Overall_3D_AP40_moderate"] == pytest.approx(ap40[("3d", 1)] / 3, rel=1e-12)
    original = {key: value for key, value, _ in reference["ret_dict"]}
    assert max(abs(ret[k] - original[k]) for k in ret) < 1e-3


@needs_shared
@pytest.mark.parametrize("case", ["car_only", "invalid_alpha"])
def test_traveller59_returns_the_originals_string_with_the_devkits_numbers(case):
    reference = REFERENCE["cases"][case]["traveller59"]
    gt, dt = annotations(case)
    text = traveller59.get_official_eval_result(gt, dt, [0, 1, 2])
    assert isinstance(text, str)
    assert lines_without_numbers(text) == lines_without_numbers(reference["result"])
    moderate = traveller59.get_official_eval_result(gt, dt, [0], difficultys=[1])
    assert lines_without_numbers(moderate) == lines_without_numbers(reference["result_moderate"])
    if case == "car_only":
        _, ap11 = devkit(11)
        first_3d_line = next(line for line in text.split("\n") if line.startswith("3d"))
        assert first_3d_line == "3d   AP:" + ", ".join(f"{ap11[('3d', d)]:.2f}" for d in range(3))
        assert moderate.split("\n")[3] == f"3d   AP:{ap11[('3d', 1)]:.2f}"
    originals = [float(v) for v in NUMBER.findall(reference["result"])]
    assert max(abs(a - b) for a, b in zip(map(float, NUMBER.findall(text)), originals)) < 0.0101  # last digit


@needs_shared
def test_traveller59_coco_style_averages_the_devkit_over_ten_overlaps():
    # (The original raises a TypeError with numpy >= 1.18, so there is no recording: this is its
    # definition, R11 averaged over the overlaps 0.50, 0.55, ..., 0.95 for Car.)
    gt, dt = annotations("car_only")
    coco = traveller59.get_coco_eval_result(gt, dt, [0])
    lines = coco.split("\n")
    assert lines[0] == "Car coco AP@0.50:0.05:0.95:" and [line[:8] for line in lines[1:5]] == \
        ["bbox AP:", "bev  AP:", "3d   AP:", "aos  AP:"]
    at = [monolss.evaluate_frames(gt, dt, dimensions="lhw", classes=["Car"], overlaps={"Car": (t, t, t)})
          for t in np.linspace(0.5, 0.95, 10)]
    assert lines[3] == "3d   AP:" + ", ".join(f"{np.mean([r.ap('Car', '3d', d, 11) for r in at]):.2f}" for d in range(3))


def test_what_the_devkit_cannot_evaluate_is_refused_by_name():
    frame = {"name": np.array(["Car"]), "truncated": np.zeros(1), "occluded": np.zeros(1), "alpha": np.zeros(1),
             "bbox": np.array([[10.0, 20.0, 110.0, 80.0]]), "dimensions": np.array([[3.9, 1.5, 1.6]]),
             "location": np.array([[2.0, 1.7, 33.5]]), "rotation_y": np.zeros(1), "score": np.ones(1)}
    with pytest.raises(monolss.Error, match="z_axis=2: only 1"):
        traveller59.get_official_eval_result([frame], [frame], 0, z_axis=2)
    with pytest.raises(monolss.Error, match="z_center=0.5"):
        traveller59.get_official_eval_result([frame], [frame], 0, z_center=0.5)
    with pytest.raises(monolss.Error, match="'tractor' is not a KITTI class"):
        traveller59.get_official_eval_result([frame], [frame], "tractor")
    with pytest.raises(monolss.Error, match="difficultys"):
        traveller59.get_official_eval_result([frame], [frame], 0, difficultys=[3])
    with pytest.raises(monolss.Error, match="has no class 'car'"):
        kitti_object_eval_python.get_official_eval_result([frame], [frame], ["car"])
    with pytest.raises(monolss.Error, match="has no class number 7"):
        kitti_object_eval_python.get_official_eval_result([frame], [frame], [7])
    with pytest.raises(monolss.Error, match="at least one evaluation type"):
        mmdet3d.kitti_eval([frame], [frame], ["Car"], eval_types=[])
    with pytest.raises(monolss.Error, match="unknown type 'segm'"):
        mmdet3d.kitti_eval([frame], [frame], ["Car"], eval_types=["segm"])
    with pytest.raises(monolss.Error, match="same number of frames"):
        kitti_object_eval_python.get_official_eval_result([frame], [], ["Car"])
    no_alpha = {key: value for key, value in frame.items() if key != "alpha"}
    for drop_in in (lambda: kitti_object_eval_python.get_official_eval_result([frame], [no_alpha], ["Car"]),
                    lambda: mmdet3d.kitti_eval([no_alpha], [frame], ["Car"]),
                    lambda: traveller59.get_official_eval_result([frame], [no_alpha], 0)):
        with pytest.raises(monolss.Error, match="a frame has no 'alpha'"):
            drop_in()


@needs_shared
def test_kitti_common_annotations_read_in_the_wrong_order_raise():
    gt, dt = annotations("car_only", np.float64)
    with pytest.raises(monolss.Error, match=r"gt\[0\]: a (Car|Pedestrian)'s dimensions .* with dimensions='hwl'"):
        monolss.evaluate_frames(gt, dt, dimensions="hwl")
    right = monolss.evaluate_frames(gt, dt, dimensions="lhw", classes=["Car"])
    r, _ = devkit()
    assert right.ap("Car", "3d", "moderate") == r.ap("Car", "3d", "moderate")
