"""Drop-in replacements for the evaluators other projects call."""
from . import kitti_object_eval_python

__all__ = ["kitti_object_eval_python"]
