"""monolss: MonoLSS monocular 3D detection, Ceres box refinement and devkit-exact KITTI evaluation.

evaluate(gt_dir, det_dir, ...)      KITTI evaluation of result files, exactly like the official devkit
evaluate_frames(gt, dt, dimensions=...)   the same in memory, from per-frame annotation dicts
Refiner(enable=..., ...)            the Ceres refiner: .refine(frames), .refine_dir(root, split, det_dir) (the
                                    pipeline of `monolss refine`, its defaults included)
Detector(weights, ...)              MonoLSS on one image: .detect(image, P2); read_image(path)
detect_files(weights, out, ...)     `monolss detect` on files: a split, images or a video
submit(weights, kitti_root, out, ...)   `monolss submit`: a checked test-server archive; submit_merge(parts, out)
synth.scenes(...), synth.predictions(...)   synthetic KITTI roots and predictions
compat.kitti_object_eval_python     drop-ins with the devkit's numbers: OpenPCDet's get_official_eval_result(),
compat.mmdet3d, compat.traveller59  mmdetection3d's kitti_eval(), traveller59's get_official_eval_result()
Error                               bad input (a ValueError), with file, line and field
"""
from . import _monolss, _signatures

_signatures.wrap_module(_monolss)  # inspect.signature, and TypeErrors that name the argument
from ._monolss import (Detector, Error, EvalResult, Refiner, detect_files, evaluate, evaluate_frames, read_image, submit,
                       submit_merge, synth)

__version__ = "0.2.0"

__all__ = ["Detector", "Error", "EvalResult", "Refiner", "detect_files", "evaluate", "evaluate_frames", "read_image", "submit",
           "submit_merge", "synth", "compat"]

from . import compat  # noqa: E402  (after the names it uses)
