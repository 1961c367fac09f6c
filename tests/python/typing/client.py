"""A client of the monolss package as a user writes one: `mypy --strict` passes on it
(tests/python/test_typing.py). It is type-checked, not run."""
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import numpy.typing as npt

import monolss
from monolss.compat import mmdet3d, traveller59
from monolss.compat.kitti_object_eval_python import get_official_eval_result


def car_3d_moderate(kitti: Path, results: Path) -> float:
    result: monolss.EvalResult = monolss.evaluate(kitti / "training" / "label_2", results,
                                                  split=str(kitti / "ImageSets" / "val.txt"), classes=["Car"])
    print(result.table(), result.num_frames, result.classes, result.num_gt("Car"))
    curves: npt.NDArray[np.float64] = result.curve("Car", "3d")
    print(curves.shape, result.as_dict()["classes"])
    return result.ap("Car", "3d", "moderate")


def in_memory(gt: List[Dict[str, Any]], dt: List[Dict[str, Any]]) -> str:
    result = monolss.evaluate_frames(gt, dt, dimensions="lhw", classes=("Car", "Pedestrian"), threads=2)
    text, numbers = get_official_eval_result(gt, dt, ["Car", "Pedestrian", "Cyclist"])
    mm_text, mm_numbers = mmdet3d.kitti_eval(gt, dt, ["Car"], eval_types=["bbox", "3d"])
    print(numbers["Car_3d/moderate_R40"], mm_numbers)
    return text + mm_text + traveller59.get_official_eval_result(gt, dt, 0, difficultys=[1]) + str(result.ap("Car"))


def refine_and_detect(weights: Path, image_path: str, calib: str) -> int:
    refiner = monolss.Refiner(sigmas={"ground": 0.3}, threads=2, max_iterations=None)
    refined, summary = refiner.refine_dir(kitti_root="kitti", split="val", det_dir="results")
    print(repr(refiner), summary, len(refined))
    detector = monolss.Detector(str(weights), threads=2, threshold=0.25)
    image: npt.NDArray[np.uint8] = monolss.read_image(image_path)
    boxes: Dict[str, Any] = detector.detect(image, calib)
    again, _ = refiner.refine([{"P2": calib, "width": 1242, "height": 375, "detections": boxes}], dimensions="hwl")
    files = monolss.detect_files(weights, "out", images="list.txt", intrinsics="700,700,600,180", threads=2,
                                 input_size=(1280, 384))
    monolss.synth.scenes("synthetic", frames=3, size=(640, 192))
    monolss.submit(weights, "kitti", "submission.zip", shard_index=0, shard_count=2)
    try:
        monolss.submit_merge(["a.work", "b.work"], "merged.zip", overwrite=True)
    except monolss.Error as e:
        print(e)
    return int(files["frames"]) + len(again)
