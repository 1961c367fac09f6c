// monolss detect: MonoLSS detections for one image or a KITTI split, as KITTI result files with
// detection sidecars (depth sigma, 49 samples), and optional pictures.
#include <cstdio>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>

#include "apps/command.h"
#include "apps/option_checks.h"
#include "monolss/core/image_io.h"
#include "monolss/core/atomic_file.h"
#include "monolss/core/calibration.h"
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
  std::string weights, image, calib, kitti_root, split, part, out, viz;
  double threshold = 0.2;
  int threads = 0, batch = 1;
  bool overwrite = false;
  std::vector<int> input_size = {1280, 384};
};

struct Frame {
  std::string id, image_path, calib_path;
  Calibration calib;  // read before the run starts
};

struct LoadedFrame {
  cv::Mat image;
  Calibration calib;
};

LoadedFrame Load(const Frame& f) {
  LoadedFrame loaded;
  loaded.image = ReadImage(f.image_path);
  loaded.calib = f.calib;
  return loaded;
}

std::vector<Frame> Frames(const DetectArgs& args) {
  if (!args.image.empty()) {
    if (args.calib.empty() || !args.kitti_root.empty()) {
      throw Error("give --image with --calib, or --kitti-root with --split");
    }
    return {{std::filesystem::path(args.image).stem().string(), args.image, args.calib, {}}};
  }
  if (args.kitti_root.empty() || args.split.empty()) {
    throw Error("give --image with --calib, or --kitti-root with --split");
  }
  const KittiRoot root(args.kitti_root);
  const std::string part_name = args.part.empty() ? (args.split == "test" ? "testing" : "training") : args.part;
  if (part_name != "training" && part_name != "testing") throw Error("--part must be training or testing");
  const KittiPart part = part_name == "testing" ? KittiPart::kTesting : KittiPart::kTraining;
  std::vector<Frame> frames;
  for (const std::string& id : root.ReadSplit(args.split)) {
    frames.push_back({id, root.ImagePath(id, part), root.CalibPath(id, part), {}});
  }
  return frames;
}

int RunDetect(const DetectArgs& args) {
  std::vector<Frame> frames = Frames(args);
  RunPaths paths;
  paths.Input("--weights", args.weights).Input("--image", args.image).Input("--calib", args.calib);
  if (!args.kitti_root.empty()) {
    const KittiRoot root(args.kitti_root);
    paths.Input("--split", root.SplitPath(args.split));
    for (const KittiPart part : {KittiPart::kTraining, KittiPart::kTesting}) {
      paths.Input("the images of --kitti-root", root.ImageDir(part))
          .Input("the calibrations of --kitti-root", root.CalibDir(part))
          .Input("the labels of --kitti-root", root.LabelDir(part));
    }
  }
  paths.OutputDir("--out", args.out).OutputDir("--viz", args.viz).Check();
  // Every frame's files before the network loads, not when the run reaches the frame.
  for (Frame& frame : frames) {
    if (!std::filesystem::exists(frame.image_path)) throw Error(frame.image_path + ": missing image of frame " + frame.id);
    frame.calib = ReadCalibrationFile(frame.calib_path);
  }
  OutputSet out("--out", args.out, "detect", args.overwrite);
  std::optional<OutputSet> viz;
  if (!args.viz.empty()) viz.emplace("--viz", args.viz, "detect --viz", args.overwrite);
  detect::DetectorOptions options;
  options.weights_path = args.weights;
  options.num_threads = args.threads;
  options.score_threshold = args.threshold;
  options.input_width = args.input_size.at(0);
  options.input_height = args.input_size.at(1);
  const detect::Detector detector(options);
  ReleaseLoadingMemory();

  Progress progress("detect", static_cast<int>(frames.size()));
  int total_detections = 0;
  const auto load_batch = [&](size_t first) {
    std::vector<LoadedFrame> batch;
    for (size_t i = first; i < std::min(frames.size(), first + args.batch); ++i) batch.push_back(Load(frames[i]));
    return batch;
  };
  // Decoding the next images overlaps with the network on the current ones.
  std::future<std::vector<LoadedFrame>> next = std::async(std::launch::async, load_batch, 0);
  for (size_t first = 0; first < frames.size(); first += args.batch) {
    std::vector<LoadedFrame> batch = next.get();
    if (first + args.batch < frames.size()) {
      next = std::async(std::launch::async, load_batch, first + args.batch);
    }
    std::vector<cv::Mat> images;
    std::vector<Calibration> calibs;
    for (const LoadedFrame& f : batch) {
      images.push_back(f.image);
      calibs.push_back(f.calib);
    }
    const std::vector<std::vector<Detection>> results = detector.DetectBatch(images, calibs);
    for (size_t k = 0; k < batch.size(); ++k) {
      const Frame& frame = frames[first + k];
      WriteDetections(out.path(), frame.id, results[k]);
      total_detections += static_cast<int>(results[k].size());
      if (viz) {
        WriteFileAtomically(viz->path() + "/" + frame.id + ".png",
                            EncodePngFast(DrawDetectionPanel(images[k], results[k], calibs[k])));
      }
    }
    progress.Advance(static_cast<int>(batch.size()));
  }
  progress.Finish();
  out.Commit();
  if (viz) viz->Commit();
  std::printf("%d detections in %zu frames written to %s\n", total_detections, frames.size(),
              args.out.c_str());
  return 0;
}

}  // namespace

CommandRunner SetupDetectCommand(CLI::App* command) {
  auto args = std::make_shared<DetectArgs>();
  command->footer(
      "Run MonoLSS on one image (--image, --calib) or on a KITTI split (--kitti-root, --split). "
      "Writes OUT/<id>.txt (KITTI results: 2-decimal geometry, 4-decimal score; every image "
      "gets a file) and OUT/<id>.json (sidecar: depth sigma, the 49 per-sample depths, sigmas "
      "and LSS selection probabilities). The files appear when the run completes (until then they are "
      "in OUT.incomplete.PID); a rerun replaces the earlier run's set as a whole. A directory "
      "holding other files is refused unless --overwrite is given.");
  command->add_option("--weights", args->weights, "An official MonoLSS checkpoint")->required();
  command->add_option("--image", args->image, "One image");
  command->add_option("--calib", args->calib, "Its KITTI calibration file (P2)");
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
  command->add_option("--viz", args->viz, "Write a picture per image: 3D boxes, bird's-eye view, LSS maps");
  command->add_flag("--overwrite", args->overwrite,
                    "Write into --out/--viz even when they hold files monolss detect did not write "
                    "(those are kept; files of the same name are replaced)");
  return [args] { return RunDetect(*args); };
}

}  // namespace monolss::apps
