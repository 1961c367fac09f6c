// monolss detect: MonoLSS detections for one image or a KITTI split, as KITTI result files with
// detection sidecars (depth sigma, 49 samples), and optional pictures.
#include <cstdio>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <set>

#include <opencv2/imgproc.hpp>

#include "apps/command.h"
#include "apps/frame_source.h"
#include "apps/file_kinds.h"
#include "apps/video_io.h"
#include "apps/option_checks.h"
#include "monolss/core/image_io.h"
#include "monolss/core/atomic_file.h"
#include "monolss/core/calibration.h"
#include "monolss/core/camera.h"
#include "monolss/core/detection.h"
#include "monolss/core/detection_viz.h"
#include "monolss/core/error.h"
#include "monolss/core/output_set.h"
#include "monolss/core/run_paths.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/png_encoder.h"
#include "monolss/core/progress.h"
#include "monolss/nn/detect/detector.h"

namespace monolss::apps {
namespace {

struct DetectArgs {
  std::string weights, image, images, video, calib, intrinsics, camera, kitti_root, split, part, out, viz;
  double threshold = 0.2;
  int threads = 0, batch = 1, every = 1, max_frames = 0;
  bool overwrite = false;
  std::string virtual_camera = "auto";
  std::string convolutions = "auto";
  double virtual_focal = detect::VirtualCameraOptions().focal;
  std::vector<int> input_size = {1280, 384};
};

const char kSourceChoice[] = "give one of --image, --images, --video (with a camera), or --kitti-root with --split";

// The camera of --image/--images/--video: exactly one of --calib, --intrinsics, --camera.
Camera UserCamera(const DetectArgs& args) {
  const int given = !args.calib.empty() + !args.intrinsics.empty() + !args.camera.empty();
  if (given != 1) {
    throw Error(std::string(given == 0 ? "no camera: " : "more than one camera: ") +
                "give one of --calib (a KITTI calibration), --intrinsics fx,fy,cx,cy or --camera (an OpenCV or "
                "ROS camera YAML, or a KITTI calibration)");
  }
  if (!args.calib.empty()) return CameraFromCalibration(ReadCalibrationFile(args.calib));
  if (!args.intrinsics.empty()) return ParseIntrinsics(args.intrinsics);
  return ReadCameraFile(args.camera);
}

std::vector<FrameFile> KittiFrames(const DetectArgs& args) {
  const KittiRoot root(args.kitti_root);
  const std::string part_name = args.part.empty() ? (args.split == "test" ? "testing" : "training") : args.part;
  if (part_name != "training" && part_name != "testing") throw Error("--part must be training or testing");
  const KittiPart part = part_name == "testing" ? KittiPart::kTesting : KittiPart::kTraining;
  std::vector<FrameFile> frames;
  for (const std::string& id : root.ReadSplit(args.split)) {
    frames.push_back({id, root.ImagePath(id, part), {}});
  }
  frames = Subsample(std::move(frames), args.every, args.max_frames);
  // Every frame's calibration before the network loads, not when the run reaches the frame.
  for (FrameFile& frame : frames) frame.camera = CameraFromCalibration(ReadCalibrationFile(root.CalibPath(frame.id, part)));
  return frames;
}

// Also declares the folders of a list file's images as inputs.
std::unique_ptr<FrameSource> OpenSource(const DetectArgs& args, RunPaths* paths) {
  const int sources = !args.image.empty() + !args.images.empty() + !args.video.empty() + !args.kitti_root.empty();
  if (sources != 1) throw Error(kSourceChoice);
  if (!args.kitti_root.empty()) {
    if (args.split.empty()) throw Error("--kitti-root needs --split");
    if (!args.calib.empty() || !args.intrinsics.empty() || !args.camera.empty()) {
      throw Error("--kitti-root brings each frame's calibration; --calib, --intrinsics and --camera are for "
                  "--image, --images and --video");
    }
    return ImageFrames(KittiFrames(args));
  }
  if (!args.split.empty() || !args.part.empty()) throw Error("--split and --part go with --kitti-root");
  const Camera camera = UserCamera(args);
  if (!args.video.empty()) return VideoFrames(args.video, camera, args.every, args.max_frames);
  if (!args.image.empty()) return ImageFrames({{std::filesystem::path(args.image).stem().string(), args.image, camera}});
  std::vector<std::string> skipped;
  std::vector<FrameFile> files = ListImages(args.images, camera, &skipped);
  std::set<std::string> folders;
  for (const FrameFile& f : files) folders.insert(std::filesystem::path(f.image_path).parent_path().string());
  for (const std::string& folder : folders) paths->Input("the images listed in --images", folder);
  if (!skipped.empty()) {
    std::string names;
    for (size_t i = 0; i < std::min<size_t>(skipped.size(), 5); ++i) names += (i ? ", " : "") + skipped[i];
    std::fprintf(stderr, "monolss: skipping %zu file(s) of %s that are not PNG or JPEG images (%s%s)\n",
                 skipped.size(), args.images.c_str(), names.c_str(), skipped.size() > 5 ? ", ..." : "");
  }
  return ImageFrames(Subsample(std::move(files), args.every, args.max_frames));
}

detect::VirtualCameraOptions VirtualCamera(const DetectArgs& args) {
  detect::VirtualCameraOptions v;
  v.mode = detect::ParseVirtualCameraMode(args.virtual_camera, "--virtual-camera");
  v.focal = args.virtual_focal;
  return v;
}

// The pictures of a run: a PNG per frame in a folder, or the frames of one video file.
class VizWriter {
 public:
  VizWriter(const std::string& target, bool overwrite, double fps) {
    if (IsVideoFileName(target)) {
      video_.emplace(target, fps);
    } else {
      folder_.emplace("--viz", target, "detect --viz", overwrite);
    }
  }
  void Add(const std::string& id, const cv::Mat& panel) {
    if (video_) return video_->Add(panel);
    WriteFileAtomically(folder_->path() + "/" + id + ".png", EncodePngFast(panel));
  }
  void Commit() { video_ ? video_->Commit() : folder_->Commit(); }

 private:
  std::optional<OutputSet> folder_;
  std::optional<VideoFileOutput> video_;
};

// The picture of a frame: drawn on the undistorted image; through a virtual camera, the part of
// the image the network saw is outlined.
cv::Mat VizPanel(const SourceFrame& frame, const std::vector<Detection>& detections, const detect::CameraView& view) {
  cv::Mat image = detect::UndistortImage(frame.image, frame.camera);
  if (view.is_virtual) {
    if (image.data == frame.image.data) image = image.clone();
    const Eigen::Vector2d a = view.ToUser({-0.5, -0.5}), b = view.ToUser({view.view_width - 0.5, view.view_height - 0.5});
    cv::rectangle(image, cv::Point(cvRound(a.x()), cvRound(a.y())), cv::Point(cvRound(b.x()), cvRound(b.y())),
                  cv::Scalar(200, 200, 200), std::max(1, image.cols / 640), cv::LINE_AA);
  }
  Camera pinhole = frame.camera;
  pinhole.distortion.clear();
  return DrawDetectionPanel(image, detections, CalibrationFromCamera(pinhole));
}

int RunDetect(const DetectArgs& args) {
  RunPaths paths;
  paths.Input("--weights", args.weights).Input("--image", args.image).Input("--calib", args.calib)
      .Input("--images", args.images).Input("--video", args.video).Input("--camera", args.camera);
  if (!args.kitti_root.empty()) {
    const KittiRoot root(args.kitti_root);
    paths.Input("--split", root.SplitPath(args.split));
    for (const KittiPart part : {KittiPart::kTraining, KittiPart::kTesting}) {
      paths.Input("the images of --kitti-root", root.ImageDir(part))
          .Input("the calibrations of --kitti-root", root.CalibDir(part))
          .Input("the labels of --kitti-root", root.LabelDir(part));
    }
  }
  paths.OutputDir("--out", args.out);
  if (IsVideoFileName(args.viz)) {
    paths.OutputFile("--viz", args.viz);
  } else {
    paths.OutputDir("--viz", args.viz);
  }
  paths.Check();  // before the source is opened: a misplaced output is the first thing said
  const std::unique_ptr<FrameSource> source = OpenSource(args, &paths);
  paths.Check();  // again, with the folders of a list file's images
  const bool own_camera = args.kitti_root.empty();
  OutputSet out("--out", args.out, "detect", args.overwrite);
  std::optional<VizWriter> viz;
  if (!args.viz.empty()) viz.emplace(args.viz, args.overwrite, source->frames_per_second());
  detect::DetectorOptions options;
  options.weights_path = args.weights;
  options.num_threads = args.threads;
  options.score_threshold = args.threshold;
  options.input_width = args.input_size.at(0);
  options.input_height = args.input_size.at(1);
  options.virtual_camera = VirtualCamera(args);
  for (const auto& [name, algorithm] : detect::kConvolutionAlgorithmNames) {
    if (args.convolutions == name) options.convolutions = algorithm;
  }
  const detect::Detector detector(options);
  ReleaseLoadingMemory();

  Progress progress("detect", std::max(0, source->expected_frames()));
  int total_detections = 0, frames_done = 0;
  std::string image_sizes;
  std::optional<Camera> written_camera;
  bool told_virtual = false;
  const auto load_batch = [&] {
    std::vector<SourceFrame> batch;
    while (static_cast<int>(batch.size()) < args.batch) {
      std::optional<SourceFrame> frame = source->Next();
      if (!frame) break;
      batch.push_back(std::move(*frame));
    }
    return batch;
  };
  // Decoding the next images overlaps with the network on the current ones.
  std::future<std::vector<SourceFrame>> next = std::async(std::launch::async, load_batch);
  for (;;) {
    std::vector<SourceFrame> batch = next.get();
    if (batch.empty()) break;
    next = std::async(std::launch::async, load_batch);
    std::vector<cv::Mat> images;
    std::vector<Camera> cameras;
    std::vector<detect::CameraView> views;
    for (const SourceFrame& f : batch) {
      images.push_back(f.image);
      cameras.push_back(f.camera);
      const detect::CameraView& view = views.emplace_back(detector.ViewFor(f.camera, f.image.cols, f.image.rows));
      if (view.is_virtual && !told_virtual && args.virtual_camera == "auto") {
        std::fprintf(stderr,
                     "monolss: the camera's focal length (fx %.1f, fy %.1f px) is not the training camera's: "
                     "detecting through a virtual camera with f = %.4f px, since the network's depths scale with "
                     "it (docs/cameras.md; --virtual-camera off feeds the image as it is)\n",
                     f.camera.fx, f.camera.fy, options.virtual_camera.focal);
        told_virtual = true;
      }
    }
    const std::vector<std::vector<Detection>> results = detector.DetectBatch(images, cameras);
    for (size_t k = 0; k < batch.size(); ++k) {
      const SourceFrame& frame = batch[k];
      WriteDetections(out.path(), frame.id, results[k]);
      total_detections += static_cast<int>(results[k].size());
      image_sizes += frame.id + " " + std::to_string(frame.image.cols) + " " + std::to_string(frame.image.rows) + "\n";
      if (own_camera && !written_camera) written_camera = frame.camera;
      if (viz) viz->Add(frame.id, VizPanel(frame, results[k], views[k]));
    }
    frames_done += static_cast<int>(batch.size());
    progress.Advance(static_cast<int>(batch.size()));
  }
  progress.Finish();
  if (own_camera && written_camera) {
    // What `monolss refine` needs without a KITTI root: the boxes' camera (P2, without the lens
    // distortion that detection removed) and each frame's image size.
    written_camera->distortion.clear();
    WriteCalibrationFile(out.path() + "/camera.txt", CalibrationFromCamera(*written_camera));
    WriteFileAtomically(out.path() + "/image_sizes.txt", image_sizes);
  }
  out.Commit();
  if (viz) viz->Commit();
  std::printf("%d detections in %d frames written to %s\n", total_detections, frames_done, args.out.c_str());
  if (const std::string problem = source->EndProblem(); !problem.empty()) {
    throw Error(problem + "; the " + std::to_string(frames_done) + " frames before it were detected and written to " +
                args.out);
  }
  return 0;
}

}  // namespace

CommandRunner SetupDetectCommand(CLI::App* command) {
  auto args = std::make_shared<DetectArgs>();
  command->footer(
      "Run MonoLSS on a KITTI split (--kitti-root, --split), or on one's own images or video (--image, "
      "--images or --video) with their camera (--calib, --intrinsics or --camera). Writes OUT/<id>.txt (KITTI results: 2-decimal geometry, 4-decimal score; every image "
      "gets a file) and OUT/<id>.json (sidecar: depth sigma, the 49 per-sample depths, sigmas "
      "and LSS selection probabilities); for one's own images also OUT/camera.txt (the boxes' camera, as a KITTI "
      "calibration) and OUT/image_sizes.txt, which `monolss refine --det-dir OUT` reads. 2D boxes are in the "
      "image's pixels (undistorted), 3D boxes in its camera's frame. The files appear when the run completes (until then they are "
      "in OUT.incomplete.PID); a rerun replaces the earlier run's set as a whole. A directory "
      "holding other files is refused unless --overwrite is given.");
  command->add_option("--weights", args->weights, "An official MonoLSS checkpoint")->required();
  command->add_option("--image", args->image, "One image (PNG or JPEG)");
  command->add_option("--images", args->images,
                      "A folder of PNG/JPEG images (by name; other files are skipped), or a text file listing "
                      "image paths; ids are the file names");
  command->add_option("--video", args->video, "A video file (FFmpeg); ids are the frame numbers, 000000, ...");
  command->add_option("--calib", args->calib, "The camera as a KITTI calibration file (P2)");
  command->add_option("--intrinsics", args->intrinsics, "The camera as fx,fy,cx,cy in pixels");
  command->add_option("--camera", args->camera,
                      "The camera as an OpenCV or ROS camera YAML (camera_matrix, distortion_coefficients, "
                      "image_width, image_height; distortion is removed) or a KITTI calibration");
  command->add_option("--kitti-root", args->kitti_root, "A KITTI root");
  command->add_option("--split", args->split, "Split name in ROOT/ImageSets or a file of ids");
  command->add_option("--part", args->part,
                      "training or testing (default: testing for the split 'test')");
  command->add_option("--out", args->out, "Output directory")->required();
  command->add_option("--threshold", args->threshold, "Heatmap score threshold")->capture_default_str()->check(InRange(0, 1));
  command->add_option("--threads", args->threads, "Threads (0: one per core)")->check(AtLeast(0));
  command->add_option("--batch", args->batch, "Images per network call")->capture_default_str()->check(InRange(1, 64));
  command->add_option("--input-size", args->input_size, "Network input W H (a model trained at another size)")
      ->expected(2)
      ->capture_default_str()
      ->check(InRange(32, 8192));
  command->add_option("--convolutions", args->convolutions,
                      "How the 3x3 convolutions run. auto: by a rule measured per CPU kind (the engine's own "
                      "Winograd on AVX2); fastest: per layer, the faster of the engine's Winograd and oneDNN's, "
                      "timed at load (a few seconds); winograd: the engine's wherever it applies; direct: oneDNN's "
                      "direct ones only")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "fastest", "winograd", "direct"}));
  command->add_option("--every", args->every, "Every N-th frame of the video, folder or split")
      ->capture_default_str()
      ->check(AtLeast(1));
  command->add_option("--max-frames", args->max_frames, "At most this many frames (0: all)")
      ->capture_default_str()
      ->check(AtLeast(0));
  command->add_option("--virtual-camera", args->virtual_camera,
                      "auto: see images whose focal length differs from the training camera's through a "
                      "virtual camera with --virtual-focal (docs/cameras.md); on: always; off: never")
      ->capture_default_str();
  command->add_option("--virtual-focal", args->virtual_focal, "The training camera's focal length, pixels")
      ->default_str("721.5377")  // KITTI's P2; CLI11 would print 6 digits
      ->check(InRange(10, 1e5));
  command->add_option("--viz", args->viz,
                      "Pictures: 3D boxes, bird's-eye view, LSS maps; a folder (a PNG per frame) or a video "
                      "file (.avi, .mp4, .mkv)");
  command->add_flag("--overwrite", args->overwrite,
                    "Write into --out/--viz even when they hold files monolss detect did not write "
                    "(those are kept; files of the same name are replaced)");
  return [args] { return RunDetect(*args); };
}

}  // namespace monolss::apps
