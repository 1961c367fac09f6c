#include "monolss/apps/pipeline/detection.h"

#include <cstdio>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "apps/video/file_kinds.h"
#include "apps/video/video_io.h"
#include "monolss/apps/pipeline/frame_source.h"
#include "monolss/apps/pipeline/own_frames.h"
#include "monolss/core/atomic_file.h"
#include "monolss/core/calibration.h"
#include "monolss/core/camera.h"
#include "monolss/core/detection.h"
#include "monolss/core/detection_viz.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_file.h"
#include "monolss/core/output_set.h"
#include "monolss/core/png_encoder.h"
#include "monolss/core/progress.h"
#include "monolss/core/run_paths.h"
#include "monolss/nn/detect/memory_estimate.h"

namespace monolss::pipeline {
namespace {

using apps::IsVideoFileName;

// A picture or video name that --viz cannot write: taken as a folder, it would surprise.
bool IsOtherMediaName(const std::string& path) {
  if (apps::IsImageFileName(path)) return true;
  static const char* const kOthers[] = {".gif", ".bmp", ".tif", ".tiff", ".webp", ".webm", ".mov",
                                        ".mpg", ".mpeg", ".m4v", ".wmv", ".flv", ".ts", ".h264"};
  const std::string extension = apps::LowercaseExtension(path);
  for (const char* other : kOthers) {
    if (extension == other) return true;
  }
  return false;
}

const char kSourceChoice[] = "give one of --image, --images, --video (with a camera), or --kitti-root with --split";

// The camera of --image/--images/--video: exactly one of --calib, --intrinsics, --camera.
Camera UserCamera(const DetectionOptions& o) {
  const int given = !o.calib.empty() + !o.intrinsics.empty() + !o.camera.empty();
  if (given != 1) {
    throw Error(std::string(given == 0 ? "no camera: " : "more than one camera: ") +
                "give one of --calib (a KITTI calibration), --intrinsics fx,fy,cx,cy or --camera (an OpenCV or "
                "ROS camera YAML, or a KITTI calibration)");
  }
  if (!o.calib.empty()) return CameraFromCalibration(ReadCalibrationFile(o.calib), o.calib);
  if (!o.intrinsics.empty()) return ParseIntrinsics(o.intrinsics);
  return ReadCameraFile(o.camera);
}

KittiPart PartOf(const DetectionOptions& o) {
  const std::string name = o.part.empty() ? (o.split == "test" ? "testing" : "training") : o.part;
  if (name != "training" && name != "testing") throw Error("--part must be training or testing");
  return name == "testing" ? KittiPart::kTesting : KittiPart::kTraining;
}

std::vector<FrameFile> KittiFrames(const DetectionOptions& o) {
  const KittiRoot root(o.kitti_root);
  const KittiPart part = PartOf(o);
  std::vector<FrameFile> frames;
  for (const std::string& id : root.ReadSplit(o.split)) frames.push_back({id, root.ImagePath(id, part), {}});
  frames = Subsample(std::move(frames), o.every, o.max_frames);
  // Every frame's calibration before the network loads, not when the run reaches the frame.
  for (FrameFile& frame : frames) {
    const std::string calib = root.CalibPath(frame.id, part);
    frame.camera = CameraFromCalibration(ReadCalibrationFile(calib), calib);
  }
  return frames;
}

std::vector<FrameFile> ListedImages(const DetectionOptions& o, const Camera& camera, RunPaths* paths) {
  std::vector<std::string> skipped;
  std::vector<FrameFile> files = ListImages(o.images, camera, &skipped);
  std::set<std::string> folders;
  for (const FrameFile& f : files) folders.insert(std::filesystem::path(f.image_path).parent_path().string());
  for (const std::string& folder : folders) paths->Input("the images listed in --images", folder);
  if (!skipped.empty()) {
    std::string names;
    for (size_t i = 0; i < std::min<size_t>(skipped.size(), 5); ++i) names += (i ? ", " : "") + skipped[i];
    std::fprintf(stderr, "monolss: skipping %zu file(s) of %s that are not PNG or JPEG images (%s%s)\n",
                 skipped.size(), o.images.c_str(), names.c_str(), skipped.size() > 5 ? ", ..." : "");
  }
  return Subsample(std::move(files), o.every, o.max_frames);
}

// Also declares the folders of a list file's images as inputs.
std::unique_ptr<FrameSource> OpenSource(const DetectionOptions& o, RunPaths* paths) {
  if (!o.kitti_root.empty()) return ImageFrames(KittiFrames(o), o.max_image_pixels);
  const Camera camera = UserCamera(o);
  if (!o.video.empty()) return VideoFrames(o.video, camera, o.every, o.max_frames, o.lenient);
  std::vector<FrameFile> files = o.image.empty() ? ListedImages(o, camera, paths)
                                                : std::vector<FrameFile>{{std::filesystem::path(o.image).stem().string(), o.image, camera}};
  for (const FrameFile& f : files) CheckOwnFrameId(f.id, f.image_path);
  return ImageFrames(std::move(files), o.max_image_pixels);
}

void DeclarePaths(const DetectionOptions& o, RunPaths* paths) {
  paths->Input("--weights", o.weights).Input("--image", o.image).Input("--calib", o.calib)
      .Input("--images", o.images).Input("--video", o.video).Input("--camera", o.camera);
  if (!o.kitti_root.empty()) {
    const KittiRoot root(o.kitti_root);
    paths->Input("--split", root.SplitPath(o.split));
    for (const KittiPart part : {KittiPart::kTraining, KittiPart::kTesting}) {
      paths->Input("the images of --kitti-root", root.ImageDir(part))
          .Input("the calibrations of --kitti-root", root.CalibDir(part))
          .Input("the labels of --kitti-root", root.LabelDir(part));
    }
  }
  paths->OutputDir("--out", o.out);
  if (IsVideoFileName(o.viz)) {
    paths->OutputFile("--viz", o.viz);
  } else {
    paths->OutputDir("--viz", o.viz);
  }
}

detect::DetectorOptions DetectorOptionsFrom(const DetectionOptions& o) {
  detect::DetectorOptions d;
  d.weights_path = o.weights;
  d.num_threads = o.threads;
  d.score_threshold = o.threshold;
  d.input_width = o.input_width;
  d.input_height = o.input_height;
  d.virtual_camera.mode = detect::ParseVirtualCameraMode(o.virtual_camera, "--virtual-camera");
  d.virtual_camera.focal = o.virtual_focal;
  bool known = false;
  for (const auto& [name, algorithm] : detect::kConvolutionAlgorithmNames) {
    if (o.convolutions == name) d.convolutions = algorithm, known = true;
  }
  if (!known) throw Error("--convolutions: unknown algorithm '" + o.convolutions + "'");
  known = false;
  for (const auto& [name, isa] : detect::kVectorIsaNames) {
    if (o.winograd_isa == name) d.winograd_isa = isa, known = true;
  }
  if (!known) throw Error("--winograd-isa: unknown instruction set '" + o.winograd_isa + "'");
  return d;
}

// The pictures of a run: a PNG per frame in a folder, or the frames of one video file.
class VizWriter {
 public:
  VizWriter(const std::string& target, bool overwrite, double fps) {
    if (IsVideoFileName(target)) {
      CheckReplaceable("--viz", target, IsVideoFile, overwrite);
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
  std::optional<apps::VideoFileOutput> video_;
};

// What the run will write into --out for these frames.
std::vector<std::string> ResultNames(const std::vector<std::string>& ids, bool own_frames) {
  std::vector<std::string> names;
  for (const std::string& id : ids) names.insert(names.end(), {id + ".txt", id + ".json"});
  if (own_frames) names.insert(names.end(), {kOwnCameraFile, kImageSizesFile});
  return names;
}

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

// The frames in batches; decoding the next batch overlaps with the network on the current one.
class BatchReader {
 public:
  BatchReader(FrameSource* source, int batch) : source_(source), batch_(batch) { Prefetch(); }
  std::vector<SourceFrame> Next() {
    std::vector<SourceFrame> frames = next_.get();
    if (!frames.empty()) Prefetch();
    return frames;
  }

 private:
  void Prefetch() {
    next_ = std::async(std::launch::async, [this] {
      std::vector<SourceFrame> frames;
      while (static_cast<int>(frames.size()) < batch_) {
        std::optional<SourceFrame> frame = source_->Next();
        if (!frame) break;
        frames.push_back(std::move(*frame));
      }
      return frames;
    });
  }
  FrameSource* source_;
  int batch_;
  std::future<std::vector<SourceFrame>> next_;
};

void TellVirtualCamera(const Camera& camera, double focal) {
  std::fprintf(stderr,
               "monolss: the camera's focal length (fx %.1f, fy %.1f px) is not the training camera's: detecting "
               "through a virtual camera with f = %.4f px, since the network's depths scale with it "
               "(docs/cameras.md; --virtual-camera off feeds the image as it is)\n",
               camera.fx, camera.fy, focal);
}

}  // namespace

void DetectionOptions::Validate() const {
  if (weights.empty()) throw Error("--weights is required");
  if (out.empty()) throw Error("--out is required");
  const int sources = !image.empty() + !images.empty() + !video.empty() + !kitti_root.empty();
  if (sources != 1) throw Error(kSourceChoice);
  if (!kitti_root.empty()) {
    if (split.empty()) throw Error("--kitti-root needs --split");
    if (!calib.empty() || !intrinsics.empty() || !camera.empty()) {
      throw Error("--kitti-root brings each frame's calibration; --calib, --intrinsics and --camera are for "
                  "--image, --images and --video");
    }
  } else if (!split.empty() || !part.empty()) {
    throw Error("--split and --part go with --kitti-root");
  }
  if (IsOtherMediaName(viz)) {
    throw Error("--viz " + viz + ": pictures go into a folder (a name without an extension) or a video file "
                "(.avi, .mp4 or .mkv)");
  }
  if (max_image_pixels < 1) throw Error("--max-image-pixels: expected 1 or more, got " + std::to_string(max_image_pixels));
  if (!(threshold >= 0 && threshold <= 1)) throw Error("--threshold: expected 0..1, got " + std::to_string(threshold));
  if (threads < 0) throw Error("--threads: expected 0 (one per core) or more, got " + std::to_string(threads));
  if (batch < 1 || batch > 64) throw Error("--batch: expected 1..64, got " + std::to_string(batch));
  if (every < 1) throw Error("--every: expected 1 or more, got " + std::to_string(every));
  if (max_frames < 0) throw Error("--max-frames: expected 0 (all) or more, got " + std::to_string(max_frames));
  if (input_width < 32 || input_width > 8192 || input_height < 32 || input_height > 8192) {
    throw Error("--input-size: expected 32..8192 each way, got " + std::to_string(input_width) + " " +
                std::to_string(input_height));
  }
  if (const std::string problem = detect::InputMemoryProblem(input_width, input_height); !problem.empty()) {
    throw Error("--input-size: " + problem);
  }
  DetectorOptionsFrom(*this);
}

DetectionSummary RunDetection(const DetectionOptions& o, const std::function<void()>& after_load) {
  o.Validate();
  RunPaths paths;
  DeclarePaths(o, &paths);
  paths.Check();  // before the source is opened: a misplaced output is the first thing said
  const std::unique_ptr<FrameSource> source = OpenSource(o, &paths);
  paths.Check();  // again, with the folders of a list file's images
  const bool own_frames = o.kitti_root.empty();
  std::optional<VizWriter> viz;  // its single-file check comes first: it throws before --out is staged
  if (!o.viz.empty()) viz.emplace(o.viz, o.overwrite, source->frames_per_second());
  OutputSet out("--out", o.out, "detect", o.overwrite);
  out.CheckNames(ResultNames(source->KnownIds(), own_frames));  // a directory in a result's place, before any work
  const detect::DetectorOptions options = DetectorOptionsFrom(o);
  const detect::Detector detector(options);
  if (after_load) after_load();

  Progress progress("detect", std::max(0, source->expected_frames()));
  DetectionSummary summary;
  std::vector<std::pair<std::string, ImageSize>> sizes;
  std::optional<Camera> own_camera;
  bool told_virtual = false;
  BatchReader reader(source.get(), o.batch);
  for (std::vector<SourceFrame> batch = reader.Next(); !batch.empty(); batch = reader.Next()) {
    std::vector<cv::Mat> images;
    std::vector<Camera> cameras;
    std::vector<detect::CameraView> views;
    for (const SourceFrame& f : batch) {
      images.push_back(f.image);
      cameras.push_back(f.camera);
      views.push_back(detector.ViewFor(f.camera, f.image.cols, f.image.rows));
      if (views.back().is_virtual && !told_virtual && o.virtual_camera == "auto") {
        TellVirtualCamera(f.camera, options.virtual_camera.focal);
        told_virtual = true;
      }
    }
    const std::vector<std::vector<Detection>> results = detector.DetectBatch(images, cameras);
    for (size_t k = 0; k < batch.size(); ++k) {
      const SourceFrame& frame = batch[k];
      WriteDetections(out.path(), frame.id, results[k]);
      summary.detections += static_cast<int>(results[k].size());
      sizes.push_back({frame.id, {frame.image.cols, frame.image.rows}});
      if (own_frames && !own_camera) own_camera = frame.camera;
      if (viz) viz->Add(frame.id, VizPanel(frame, results[k], views[k]));
    }
    summary.frames += static_cast<int>(batch.size());
    progress.Advance(static_cast<int>(batch.size()));
  }
  progress.Finish();
  summary.damaged_frames = source->damaged_frames();
  if (own_camera) WriteOwnFrames(out.path(), *own_camera, sizes);  // what refine needs without a KITTI root
  out.Commit();
  if (viz) viz->Commit();
  if (const std::string problem = source->EndProblem(); !problem.empty()) {
    throw Error(problem + "; the " + std::to_string(summary.frames) + " frames before it were detected and written to " +
                o.out);
  }
  return summary;
}

}  // namespace monolss::pipeline
