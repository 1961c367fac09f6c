"""Drop-in replacements for the KITTI evaluators other projects call, with the devkit's numbers:

kitti_object_eval_python   get_official_eval_result: OpenPCDet's (and MonoDLE's, GUPNet's, ...) copy
mmdet3d                    kitti_eval: mmdetection3d's
traveller59                get_official_eval_result, get_coco_eval_result: the standalone repository's
"""
from . import kitti_object_eval_python, mmdet3d, traveller59

__all__ = ["kitti_object_eval_python", "mmdet3d", "traveller59"]
