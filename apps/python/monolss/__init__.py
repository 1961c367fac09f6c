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
import json as _json

from . import _monolss
from ._monolss import (Detector, Error, EvalResult, detect_files, evaluate, evaluate_frames, read_image, submit,
                       submit_merge, synth)

__version__ = "0.2.0"


def _as_dict(self):
    """Every number of `monolss eval --json`, as Python objects."""
    return _json.loads(self.to_json())


EvalResult.as_dict = _as_dict


class Refiner(_monolss.Refiner):
    __doc__ = _monolss.Refiner.__doc__

    def __init__(self, *, enable=(), disable=(), sigmas=None, loss="cauchy", loss_scale=1.0, max_iterations=None,
                 threads=1, use_depth_samples=True, depth_sigma_scale=1.0, sequence=False, window=None):
        """The settings of `monolss refine`, with its defaults. max_iterations None: 100 per image, 1000
        with sequence. window (with sequence): frames per ground plane; None: 30 for one's own frames,
        0 (the whole recording) for a KITTI root; 0: the whole recording."""
        options = {"enable": list(enable), "disable": list(disable), "sigmas": dict(sigmas or {}), "loss": loss,
                   "loss_scale": loss_scale, "threads": threads, "use_depth_samples": use_depth_samples,
                   "depth_sigma_scale": depth_sigma_scale, "sequence": sequence}
        if max_iterations is not None:
            options["max_iterations"] = max_iterations
        if window is not None:
            options["window"] = window
        super().__init__(**options)

__all__ = ["Detector", "Error", "EvalResult", "Refiner", "detect_files", "evaluate", "evaluate_frames", "read_image", "submit",
           "submit_merge", "synth", "compat"]

from . import compat  # noqa: E402  (after the names it uses)
