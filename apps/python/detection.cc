// monolss.Detector and read_image: the torch-free detector on images in memory.
#include <cstring>
#include <map>
#include <memory>
#include <tuple>
#include <utility>

#include <opencv2/imgproc.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "annotations.h"
#include "bindings.h"
#include "monolss/apps/pipeline/detection.h"
#include "monolss/core/camera.h"
#include "monolss/core/error.h"
#include "monolss/core/image_io.h"
#include "monolss/nn/detect/detector.h"

namespace monolss::python {
namespace py = pybind11;
using namespace pybind11::literals;

namespace {

struct PyDetector {
  std::unique_ptr<detect::Detector> detector;
};

// The camera of Detector.detect: P2 (a (3,4) matrix, a KITTI calibration, or an OpenCV/ROS camera
// YAML file) or intrinsics ((fx, fy, cx, cy) or a (3,3) K), with optional OpenCV distortion.
Camera DetectCamera(const py::object& P2, const py::object& intrinsics, const py::object& distortion) {
  if (P2.is_none() == intrinsics.is_none()) throw Error("give the camera as P2 or as intrinsics (one of them)");
  Camera camera;
  if (!P2.is_none()) {
    camera = py::isinstance<py::str>(P2) ? ReadCameraFile(P2.cast<std::string>())
                                         : CameraFromCalibration(CameraFrom(P2, "P2"));
  } else {
    const auto k = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(intrinsics);
    if (k && k.ndim() == 1 && k.shape(0) == 4) {
      camera.fx = k.at(0), camera.fy = k.at(1), camera.cx = k.at(2), camera.cy = k.at(3);
    } else if (k && k.ndim() == 2 && k.shape(0) == 3 && k.shape(1) == 3) {
      std::array<double, 9> values;
      std::copy(k.data(), k.data() + 9, values.begin());
      const std::optional<Camera> pinhole = CameraFromMatrix(values);
      if (!pinhole) throw Error("intrinsics: expected K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
      camera = *pinhole;
    } else {
      throw Error("intrinsics: expected (fx, fy, cx, cy) or a (3, 3) camera matrix");
    }
  }
  if (!distortion.is_none()) {
    const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(distortion);
    if (!d || d.ndim() != 1) throw Error("distortion: expected OpenCV's coefficients (k1, k2, p1, p2[, k3, ...])");
    camera.distortion.assign(d.data(), d.data() + d.shape(0));
  }
  return camera;
}

// The keyword arguments of detect_files, one to one onto the pipeline's options.
pipeline::DetectionOptions DetectionOptionsFrom(const std::string& weights, const std::string& out, const py::kwargs& kwargs) {
  pipeline::DetectionOptions o;
  o.weights = weights, o.out = out;
  const std::map<std::string, std::string*> strings = {
      {"kitti_root", &o.kitti_root}, {"split", &o.split}, {"part", &o.part}, {"image", &o.image},
      {"images", &o.images}, {"video", &o.video}, {"calib", &o.calib}, {"intrinsics", &o.intrinsics},
      {"camera", &o.camera}, {"convolutions", &o.convolutions}, {"virtual_camera", &o.virtual_camera},
      {"viz", &o.viz}};
  const std::map<std::string, int*> ints = {
      {"every", &o.every}, {"max_frames", &o.max_frames}, {"threads", &o.threads}, {"batch", &o.batch}};
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key);
    if (const auto s = strings.find(k); s != strings.end()) *s->second = py::str(value);
    else if (const auto i = ints.find(k); i != ints.end()) *i->second = value.cast<int>();
    else if (k == "threshold") o.threshold = value.cast<double>();
    else if (k == "max_image_pixels") o.max_image_pixels = value.cast<int64_t>();
    else if (k == "virtual_focal") o.virtual_focal = value.cast<double>();
    else if (k == "overwrite") o.overwrite = value.cast<bool>();
    else if (k == "lenient") o.lenient = value.cast<bool>();
    else if (k == "input_size") std::tie(o.input_width, o.input_height) = value.cast<std::pair<int, int>>();
    else {
      std::string known;
      for (const auto& entry : strings) known += entry.first + ", ";
      for (const auto& entry : ints) known += entry.first + ", ";
      throw Error("detect_files: unknown option '" + k + "' (" + known +
                  "threshold, max_image_pixels, virtual_focal, overwrite, lenient, input_size)");
    }
  }
  return o;
}

}  // namespace

void BindDetection(py::module_& m) {
  m.def("detect_files",
        [](const std::string& weights, const std::string& out, const py::kwargs& kwargs) {
          const pipeline::DetectionOptions options = DetectionOptionsFrom(weights, out, kwargs);
          py::gil_scoped_release release;
          const pipeline::DetectionSummary s = pipeline::RunDetection(options);
          py::gil_scoped_acquire acquire;
          return py::dict("frames"_a = s.frames, "detections"_a = s.detections, "damaged_frames"_a = s.damaged_frames);
        },
        "weights"_a, "out"_a,
        "`monolss detect` on files, with its options as keywords (kitti_root and split, or image, images or "
        "video with calib, intrinsics or camera; part, every, max_frames, threshold, threads, batch, input_size=(W, H), "
        "convolutions, virtual_camera, virtual_focal, viz, overwrite, lenient): writes the same result set (OUT/<id>.txt and "
        ".json; camera.txt and image_sizes.txt for one's own frames). Returns {'frames': N, 'detections': M, 'damaged_frames': K}.");
  m.def("read_image", [](const std::string& path) {
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = ReadImage(path);
        }
        py::array_t<uint8_t> array({py::ssize_t{image.rows}, py::ssize_t{image.cols}, py::ssize_t{3}});
        for (int r = 0; r < image.rows; ++r) std::memcpy(array.mutable_data(r, 0, 0), image.ptr(r), image.cols * 3);
        return array;
      }, "path"_a, "Reads a PNG or JPEG as an HxWx3 uint8 BGR array (what Detector.detect takes).");
  py::class_<PyDetector>(m, "Detector", "MonoLSS on oneDNN (no LibTorch), from an official checkpoint.")
      .def(py::init([](const std::string& weights, int threads, double threshold, const std::string& virtual_camera,
                       double virtual_focal) {
             if (!(threshold >= 0 && threshold <= 1)) throw Error("threshold: must be in [0, 1]");
             if (threads < 0) throw Error("threads: must be 0 (one per core) or more");
             detect::DetectorOptions options;
             options.weights_path = weights;
             options.num_threads = threads;
             options.score_threshold = threshold;
             options.virtual_camera.mode = detect::ParseVirtualCameraMode(virtual_camera, "virtual_camera");
             options.virtual_camera.focal = virtual_focal;
             auto d = std::make_unique<PyDetector>();
             py::gil_scoped_release release;
             d->detector = std::make_unique<detect::Detector>(options);
             return d;
           }),
           "weights"_a, "threads"_a = 0, "threshold"_a = 0.2, "virtual_camera"_a = "auto",
           "virtual_focal"_a = detect::VirtualCameraOptions().focal,
           "weights: an official MonoLSS checkpoint (either torch.save format); threads: 0 for one per core; "
           "threshold: the heatmap score threshold. virtual_camera: 'auto' sees images whose focal length differs "
           "from the training camera's through a virtual camera of focal virtual_focal (docs/cameras.md), 'on' "
           "always, 'off' never.")
      .def("detect",
           [](const PyDetector& self, py::array_t<uint8_t, py::array::c_style> image, const py::object& P2,
              bool rgb, const py::object& intrinsics, const py::object& distortion) {
             if (image.ndim() != 3 || image.shape(2) != 3 || image.shape(0) < 1 || image.shape(1) < 1) {
               throw Error("image: expected an HxWx3 uint8 array");
             }
             const Camera camera = DetectCamera(P2, intrinsics, distortion);
             cv::Mat bgr(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)), CV_8UC3,
                         const_cast<uint8_t*>(image.data()));
             std::vector<Detection> detections;
             {
               py::gil_scoped_release release;
               cv::Mat input = bgr;
               if (rgb) cv::cvtColor(bgr, input, cv::COLOR_RGB2BGR);
               detections = self.detector->Detect(input, camera);
             }
             return AnnotationFromDetections(detections, DimensionOrder::kHwl);
           },
           "image"_a, "P2"_a = py::none(), "rgb"_a = false, py::kw_only(), "intrinsics"_a = py::none(),
           "distortion"_a = py::none(),
           "Detects objects in one image. image: HxWx3 uint8, BGR as OpenCV gives it (rgb=True for RGB). "
           "The camera: P2 (a (3,4) camera matrix, a KITTI calibration file, or an OpenCV/ROS camera YAML file) or "
           "intrinsics ((fx, fy, cx, cy) or a (3,3) K), with distortion (OpenCV's coefficients, removed in the "
           "preprocessing) if the lens has any. 2D boxes are in the image's (undistorted) pixels, 3D boxes in the "
           "camera's frame. Returns an annotation dict (dimensions h, w, l) "
           "with depth, depth_sigma and the 49 samples_depth, samples_sigma, samples_selection (N,49).");
}

}  // namespace monolss::python
