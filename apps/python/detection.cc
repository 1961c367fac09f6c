// monolss.Detector and read_image: the torch-free detector on images in memory.
#include <cstring>
#include <memory>
#include <tuple>
#include <utility>

#include <opencv2/core.hpp>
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
#include "monolss/nn/detect/preprocess.h"

namespace monolss::python {
namespace py = pybind11;
using namespace pybind11::literals;

namespace {

struct PyDetector {
  std::unique_ptr<detect::Detector> detector;
  detect::DetectorOptions options;  // for the repr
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

}  // namespace

void BindDetection(py::module_& m) {
  const pipeline::DetectionOptions defaults;
  m.def("detect_files",
        [](const std::string& weights, const std::string& out, const std::string& kitti_root, const std::string& split,
           const std::string& part, const std::string& image, const std::string& images, const std::string& video,
           const std::string& calib, const std::string& intrinsics, const std::string& camera, int every,
           int max_frames, double threshold, int threads, int batch, const std::pair<int, int>& input_size,
           const std::string& convolutions, const std::string& winograd_isa, const std::string& virtual_camera,
           double virtual_focal, const std::string& viz, int64_t max_image_pixels, bool overwrite, bool lenient) {
          pipeline::DetectionOptions o;
          o.weights = weights, o.out = out, o.kitti_root = kitti_root, o.split = split, o.part = part;
          o.image = image, o.images = images, o.video = video;
          o.calib = calib, o.intrinsics = intrinsics, o.camera = camera;
          o.every = every, o.max_frames = max_frames, o.threshold = threshold, o.threads = threads, o.batch = batch;
          std::tie(o.input_width, o.input_height) = input_size;
          o.convolutions = convolutions, o.winograd_isa = winograd_isa;
          o.virtual_camera = virtual_camera, o.virtual_focal = virtual_focal;
          o.viz = viz, o.max_image_pixels = max_image_pixels, o.overwrite = overwrite, o.lenient = lenient;
          py::gil_scoped_release release;
          const pipeline::DetectionSummary s = pipeline::RunDetection(o);
          py::gil_scoped_acquire acquire;
          return py::dict("frames"_a = s.frames, "detections"_a = s.detections, "damaged_frames"_a = s.damaged_frames);
        },
        "weights"_a, "out"_a, py::kw_only(), "kitti_root"_a = "", "split"_a = "", "part"_a = "", "image"_a = "",
        "images"_a = "", "video"_a = "", "calib"_a = "", "intrinsics"_a = "", "camera"_a = "",
        "every"_a = defaults.every, "max_frames"_a = defaults.max_frames, "threshold"_a = defaults.threshold,
        "threads"_a = defaults.threads, "batch"_a = defaults.batch,
        "input_size"_a = std::make_pair(defaults.input_width, defaults.input_height),
        "convolutions"_a = defaults.convolutions, "winograd_isa"_a = defaults.winograd_isa,
        "virtual_camera"_a = defaults.virtual_camera,
        "virtual_focal"_a = defaults.virtual_focal, "viz"_a = "", "max_image_pixels"_a = defaults.max_image_pixels,
        "overwrite"_a = false, "lenient"_a = false,
        "`monolss detect` on files, with its options as keywords: the frames (kitti_root and split, or image, images "
        "or video, with calib, intrinsics ('fx,fy,cx,cy') or camera for one's own), which of them (part, every, "
        "max_frames), the detector (threshold, threads, batch, input_size=(W, H), convolutions, winograd_isa, "
        "virtual_camera, virtual_focal), pictures (viz: a folder or a video file), overwrite and lenient. Writes "
        "the same result set (OUT/<id>.txt and .json; camera.txt and image_sizes.txt for one's own frames). "
        "Returns {'frames': N, "
        "'detections': M, 'damaged_frames': K}.");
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
             d->options = options;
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
      .def("__repr__",
           [](const PyDetector& self) {
             const detect::DetectorOptions& o = self.options;
             using Mode = detect::VirtualCameraOptions::Mode;
             const char* virtual_camera_name = o.virtual_camera.mode == Mode::kAuto ? "auto"
                                               : o.virtual_camera.mode == Mode::kOn ? "on" : "off";
             return py::str("Detector({!r}, threads={!r}, threshold={!r}, virtual_camera={!r}, virtual_focal={!r})")
                 .format(o.weights_path, o.num_threads, o.score_threshold, virtual_camera_name, o.virtual_camera.focal);
           })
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
               if (rgb) input = detect::SwapRedBlue(bgr);  // not cvtColor: see SwapRedBlue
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
