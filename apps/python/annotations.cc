#include "annotations.h"

#include <cmath>
#include <cstdio>
#include <optional>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "monolss/core/error.h"

namespace monolss::python {
namespace py = pybind11;
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string ShapeOf(const Array& array) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < array.ndim(); ++d) text += (d ? ", " : "") + std::to_string(array.shape(d));
  return text + (array.ndim() == 1 ? ",)" : ")");
}

// The field as a float64 array of shape (n) or (n, columns); n < 0 takes the field's own length.
Array Field(const py::dict& annotation, const char* key, const std::string& what, long n, long columns) {
  if (!annotation.contains(key)) throw Error(what + ": missing field '" + key + "'");
  Array array;
  try {
    array = Array::ensure(annotation[key]);
  } catch (const py::error_already_set&) {
  }
  if (!array) throw Error(what + "['" + key + "']: not an array of numbers");
  const bool empty = array.ndim() == 1 && array.shape(0) == 0;  // np.zeros(0) stands for (0, columns) too
  const bool shape_ok = columns == 0 ? array.ndim() == 1 : (array.ndim() == 2 && array.shape(1) == columns) || empty;
  if (!shape_ok || (n >= 0 && array.shape(0) != n)) {
    const std::string rows = n >= 0 ? std::to_string(n) : "N";
    const std::string expected = columns ? "(" + rows + ", " + std::to_string(columns) + ")" : "(" + rows + ",)";
    throw Error(what + "['" + key + "']: expected shape " + expected + ", got " + ShapeOf(array));
  }
  const double* data = array.data();
  for (py::ssize_t i = 0; i < array.size(); ++i) {
    if (!std::isfinite(data[i])) {
      throw Error(what + "['" + key + "']: value " + std::to_string(i) + " is not finite (" + std::to_string(data[i]) + ")");
    }
  }
  return array;
}

std::vector<std::string> Names(const py::dict& annotation, const std::string& what) {
  if (!annotation.contains("name")) throw Error(what + ": missing field 'name'");
  std::vector<std::string> names;
  for (const py::handle item : annotation["name"]) {
    if (!py::isinstance<py::str>(item) && !py::isinstance<py::bytes>(item)) {
      throw Error(what + "['name']: entries must be class names (str)");
    }
    names.push_back(py::str(item));
  }
  return names;
}

py::dict AsDict(const py::handle& annotation, const std::string& what) {
  if (!py::isinstance<py::dict>(annotation)) throw Error(what + ": expected a dict of arrays");
  return py::reinterpret_borrow<py::dict>(annotation);
}

}  // namespace

DimensionOrder ParseDimensionOrder(const std::string& text) {
  if (text == "hwl") return DimensionOrder::kHwl;
  if (text == "lhw") return DimensionOrder::kLhw;
  throw Error("dimensions: expected 'hwl' (KITTI files) or 'lhw' (kitti-object-eval-python), got '" + text + "'");
}

namespace {

// A Car's longest side is its length and it is at most 3 m high; a Pedestrian's is its height.
bool ImplausibleDimensions(const KittiObject& o) {
  const Box3D& b = o.box3d;
  if (o.type == "Car") return b.l < b.h || b.l < b.w || b.h > 3.0;
  if (o.type == "Pedestrian") return b.h < b.l || b.h < b.w;
  return false;
}

}  // namespace

void CheckDimensionOrder(const std::vector<std::vector<KittiObject>>& frames, const std::string& what,
                         DimensionOrder order) {
  int checked = 0, implausible = 0;
  const KittiObject* first = nullptr;
  size_t first_frame = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    for (const KittiObject& o : frames[f]) {
      if (o.type != "Car" && o.type != "Pedestrian") continue;
      ++checked;
      if (!ImplausibleDimensions(o)) continue;
      ++implausible;
      if (!first) first = &o, first_frame = f;
    }
  }
  if (2 * implausible <= checked) return;  // a poor detection now and then is no wrong order
  const Box3D& b = first->box3d;
  const bool hwl = order == DimensionOrder::kHwl;
  const double given[3] = {hwl ? b.h : b.l, hwl ? b.w : b.h, hwl ? b.l : b.w};
  char numbers[160];
  std::snprintf(numbers, sizeof(numbers), "(%.2f, %.2f, %.2f) reads as %.2f m high, %.2f m wide, %.2f m long",
                given[0], given[1], given[2], b.h, b.w, b.l);
  throw Error(what + "[" + std::to_string(first_frame) + "]: a " + first->type + "'s dimensions " + numbers +
              " with dimensions='" + (hwl ? "hwl" : "lhw") + "', as " + std::to_string(implausible) + " of the " +
              std::to_string(checked) + " Cars and Pedestrians of " + what +
              " do: the columns are in another order (KITTI's files are 'hwl', kitti-object-eval-python's "
              "annotations 'lhw')");
}

std::vector<KittiObject> ObjectsFromAnnotation(const py::handle& handle, const std::string& what, bool needs_score,
                                               DimensionOrder order) {
  const py::dict annotation = AsDict(handle, what);
  const std::vector<std::string> names = Names(annotation, what);
  const long n = static_cast<long>(names.size());
  const Array truncated = Field(annotation, "truncated", what, n, 0), occluded = Field(annotation, "occluded", what, n, 0);
  const Array alpha = Field(annotation, "alpha", what, n, 0), bbox = Field(annotation, "bbox", what, n, 4);
  const Array dims = Field(annotation, "dimensions", what, n, 3), location = Field(annotation, "location", what, n, 3);
  const Array rotation = Field(annotation, "rotation_y", what, n, 0);
  Array score;
  if (needs_score) score = Field(annotation, "score", what, n, 0);
  std::vector<KittiObject> objects(n);
  for (long i = 0; i < n; ++i) {
    KittiObject& o = objects[i];
    o.type = names[i];
    o.truncated = truncated.at(i);
    o.occluded = static_cast<int>(occluded.at(i));
    o.alpha = alpha.at(i);
    o.box = {bbox.at(i, 0), bbox.at(i, 1), bbox.at(i, 2), bbox.at(i, 3)};
    if (order == DimensionOrder::kHwl) {
      o.box3d.h = dims.at(i, 0), o.box3d.w = dims.at(i, 1), o.box3d.l = dims.at(i, 2);
    } else {
      o.box3d.l = dims.at(i, 0), o.box3d.h = dims.at(i, 1), o.box3d.w = dims.at(i, 2);
    }
    o.box3d.x = location.at(i, 0), o.box3d.y = location.at(i, 1), o.box3d.z = location.at(i, 2);
    o.box3d.ry = rotation.at(i);
    if (needs_score) o.score = score.at(i);
  }
  return objects;
}

py::dict AnnotationFromDetections(const std::vector<Detection>& detections, DimensionOrder order) {
  const py::ssize_t n = static_cast<py::ssize_t>(detections.size());
  py::list names;
  Array truncated(n), occluded(n), alpha(n), rotation(n), score(n), depth(n), sigma(n);
  Array bbox({n, py::ssize_t{4}}), dims({n, py::ssize_t{3}}), location({n, py::ssize_t{3}});
  bool all_samples = true;  // an empty list too: a frame without detections gives (0, 49) arrays
  for (py::ssize_t i = 0; i < n; ++i) {
    const KittiObject& o = detections[i].object;
    names.append(o.type);
    truncated.mutable_at(i) = o.truncated, occluded.mutable_at(i) = o.occluded, alpha.mutable_at(i) = o.alpha;
    const double box[4] = {o.box.x1, o.box.y1, o.box.x2, o.box.y2};
    for (int k = 0; k < 4; ++k) bbox.mutable_at(i, k) = box[k];
    const double hwl[3] = {o.box3d.h, o.box3d.w, o.box3d.l}, lhw[3] = {o.box3d.l, o.box3d.h, o.box3d.w};
    for (int k = 0; k < 3; ++k) dims.mutable_at(i, k) = order == DimensionOrder::kHwl ? hwl[k] : lhw[k];
    location.mutable_at(i, 0) = o.box3d.x, location.mutable_at(i, 1) = o.box3d.y, location.mutable_at(i, 2) = o.box3d.z;
    rotation.mutable_at(i) = o.box3d.ry;
    score.mutable_at(i) = o.score.value_or(1.0);
    depth.mutable_at(i) = detections[i].depth, sigma.mutable_at(i) = detections[i].depth_sigma;
    all_samples = all_samples && detections[i].samples.has_value();
  }
  py::dict annotation;
  annotation["name"] = py::module_::import("numpy").attr("array")(names, py::arg("dtype") = "U");
  annotation["truncated"] = truncated, annotation["occluded"] = occluded, annotation["alpha"] = alpha;
  annotation["bbox"] = bbox, annotation["dimensions"] = dims, annotation["location"] = location;
  annotation["rotation_y"] = rotation, annotation["score"] = score;
  annotation["depth"] = depth, annotation["depth_sigma"] = sigma;
  if (all_samples) {
    Array samples_depth({n, py::ssize_t{kNumDepthSamples}}), samples_sigma({n, py::ssize_t{kNumDepthSamples}}),
        selection({n, py::ssize_t{kNumDepthSamples}});
    for (py::ssize_t i = 0; i < n; ++i) {
      const DepthSamples& s = *detections[i].samples;
      for (int k = 0; k < kNumDepthSamples; ++k) {
        samples_depth.mutable_at(i, k) = s.depth[k], samples_sigma.mutable_at(i, k) = s.sigma[k];
        selection.mutable_at(i, k) = s.selection[k];
      }
    }
    annotation["samples_depth"] = samples_depth, annotation["samples_sigma"] = samples_sigma;
    annotation["samples_selection"] = selection;
  }
  return annotation;
}

std::vector<Detection> DetectionsFromAnnotation(const py::handle& handle, const std::string& what,
                                                DimensionOrder order) {
  const std::vector<KittiObject> objects = ObjectsFromAnnotation(handle, what, true, order);
  const py::dict annotation = AsDict(handle, what);
  const long n = static_cast<long>(objects.size());
  std::vector<Detection> detections(n);
  std::optional<Array> sigma;  // optional: without it the refiner uses its depth model
  if (annotation.contains("depth_sigma")) sigma = Field(annotation, "depth_sigma", what, n, 0);
  const bool has_samples = annotation.contains("samples_depth");
  Array samples[3];
  if (has_samples) {
    const char* keys[3] = {"samples_depth", "samples_sigma", "samples_selection"};
    for (int k = 0; k < 3; ++k) samples[k] = Field(annotation, keys[k], what, n, kNumDepthSamples);
  }
  for (long i = 0; i < n; ++i) {
    detections[i].object = objects[i];
    detections[i].depth = objects[i].box3d.z;
    if (sigma) {
      detections[i].depth_sigma = sigma->at(i);
      if (!(detections[i].depth_sigma > 0) && detections[i].depth_sigma != -1) {  // as in sidecars
        throw Error(what + "['depth_sigma']: value " + std::to_string(i) + " must be positive (or -1: unknown)");
      }
    }
    if (has_samples) {
      DepthSamples s;
      for (int k = 0; k < kNumDepthSamples; ++k) {
        s.depth[k] = samples[0].at(i, k), s.sigma[k] = samples[1].at(i, k), s.selection[k] = samples[2].at(i, k);
      }
      detections[i].samples = s;
    }
  }
  return detections;
}

}  // namespace monolss::python
