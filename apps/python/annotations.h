// Per-frame annotation dicts (the layout of kitti-object-eval-python, which OpenPCDet,
// mmdetection3d and the MonoDLE family pass around) to and from KittiObject lists.
//   name (N,) str, truncated (N,), occluded (N,), alpha (N,), bbox (N,4) x1 y1 x2 y2,
//   dimensions (N,3), location (N,3) bottom centre in camera coordinates, rotation_y (N,),
//   score (N,) for detections.
// Every array is checked: its shape, and finite values; errors name the frame and the field.
#pragma once

#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "monolss/core/detection.h"
#include "monolss/core/kitti_label.h"

namespace monolss::python {

// The order of the three `dimensions` columns: KITTI's files (h, w, l) or
// kitti-object-eval-python's annotations (l, h, w).
enum class DimensionOrder { kHwl, kLhw };
DimensionOrder ParseDimensionOrder(const std::string& text);

// Raises Error when the dimensions cannot be in `order`: most Cars not longest along l (or over
// 3 m high), or most Pedestrians not tallest along h. No object of KITTI's training labels is
// either. frames[i] is named what + "[i]" (e.g. "gt[4]"), the first frame with such an object.
void CheckDimensionOrder(const std::vector<std::vector<KittiObject>>& frames, const std::string& what,
                         DimensionOrder order);

// `what` names the frame in errors, e.g. "dt_annos[3]".
std::vector<KittiObject> ObjectsFromAnnotation(const pybind11::handle& annotation, const std::string& what,
                                               bool needs_score, DimensionOrder order);

// Detections (with depth, sigma and the 49 samples when present) as an annotation dict plus
// depth, depth_sigma and, when every detection has them (so also for none), samples_depth/sigma/selection (N,49).
pybind11::dict AnnotationFromDetections(const std::vector<Detection>& detections, DimensionOrder order);

// Detections from an annotation dict with optional depth_sigma (N,) and samples_* (N,49).
std::vector<Detection> DetectionsFromAnnotation(const pybind11::handle& annotation, const std::string& what,
                                                DimensionOrder order);

}  // namespace monolss::python
