#include "apps/refine_inputs.h"
#include "apps/option_checks.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "monolss/core/image_io.h"
#include "monolss/core/calibration.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/parallel.h"

namespace monolss::apps {
namespace fs = std::filesystem;
namespace {

// Width and height from a PNG's IHDR chunk, without decoding the image.
std::optional<std::pair<int, int>> PngSize(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char header[24];
  if (!in.read(reinterpret_cast<char*>(header), sizeof header)) return std::nullopt;
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!std::equal(kSignature, kSignature + 8, header)) return std::nullopt;
  auto be32 = [&](int at) {
    return (header[at] << 24) | (header[at + 1] << 16) | (header[at + 2] << 8) | header[at + 3];
  };
  return std::make_pair(be32(16), be32(20));
}

std::optional<std::pair<int, int>> ImageSize(const std::string& path) {
  if (!fs::exists(path)) return std::nullopt;
  if (auto size = PngSize(path)) return size;
  return ReadImageSize(path);
}

// Some frames with sidecars and some without is most often an incomplete copy: say which, and
// what the refiner does for them.
void WarnAboutMissingSidecars(const std::vector<std::string>& ids, const std::vector<char>& has_sidecar) {
  std::vector<std::string> missing;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!has_sidecar[i]) missing.push_back(ids[i]);
  }
  if (missing.empty() || missing.size() == ids.size()) return;
  std::string examples;
  for (size_t i = 0; i < std::min<size_t>(missing.size(), 5); ++i) examples += (i ? ", " : "") + missing[i];
  std::fprintf(stderr,
               "monolss: warning: %zu of %zu frames have no sidecar (%s%s): their objects are refined "
               "with the depth-error model's sigma instead of the network's, and without depth samples\n",
               missing.size(), ids.size(), examples.c_str(), missing.size() > 5 ? ", ..." : "");
}

}  // namespace

void DeclareRefineInputs(const RefineArgs& args, RunPaths* paths) {
  paths->Input("--det-dir", args.det_dir).Input("--sidecar-dir", args.sidecar_dir).Input("--image-sizes", args.image_sizes);
  if (args.kitti_root.empty()) return;
  const KittiRoot root(args.kitti_root);
  paths->Input("--split", root.SplitPath(args.split))
      .Input("the labels of --kitti-root", root.LabelDir())
      .Input("the calibrations of --kitti-root", root.CalibDir())
      .Input("the images of --kitti-root", root.ImageDir())
      .Input("the image sizes of --kitti-root", root.PartDir(KittiPart::kTraining) + "/image_sizes.txt");
}

void AddRefineOptions(CLI::App* command, RefineArgs* args) {
  command->add_option("--kitti-root", args->kitti_root,
                      "KITTI root (calibrations, image sizes); without it, --det-dir is `monolss detect`'s output "
                      "for one's own images or video (its camera.txt and image_sizes.txt)")
      ->check(CLI::ExistingDirectory);
  command->add_option("--split", args->split, "Split: a name in ROOT/ImageSets or a path (with --kitti-root)");
  command->add_option("--det-dir", args->det_dir, "Detections to refine (<id>.txt, KITTI format)")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--sidecar-dir", args->sidecar_dir,
                      "Directory of <id>.json sidecars (default: beside the .txt files)")
      ->check(CLI::ExistingDirectory);
  command->add_option("--image-sizes", args->image_sizes,
                      "'id width height' lines, for frames without images (default: "
                      "ROOT/training/image_sizes.txt when present)")
      ->check(CLI::ExistingFile);
  command->add_option("--threads", args->threads, "Images refined in parallel (0: one per core)")
      ->check(AtLeast(0))
      ->capture_default_str();
  command->add_flag("--sequence", args->sequence,
                    "Solve each recording (frames with the same calibration: a video) as one problem with "
                    "one shared ground plane");
  command->add_option("--window", args->window,
                      "With --sequence: one ground plane per window of this many consecutive frames of a "
                      "recording (0: one for the whole recording; default: 30 for one's own video or images, "
                      "0 for a KITTI root, whose recordings are days, not drives; docs/cameras.md)")
      ->check(AtLeast(0));
  command->add_option("--enable", args->enable,
                      "Terms to switch on (overlap is off by default): box2d, centre, depth, "
                      "dims, yaw, ground, overlap")
      ->delimiter(',');
  command->add_option("--disable", args->disable, "Terms to switch off (after --enable)")
      ->delimiter(',');
  command->add_option("--sigma", args->sigmas, "Term sigmas, e.g. ground=0.3,box2d=6")
      ->delimiter(',');
  command->add_option("--loss", args->loss, "Robust loss on data terms: huber, cauchy, none")
      ->capture_default_str();
  command->add_option("--loss-scale", args->loss_scale, "Robust loss scale, in sigmas")
      ->capture_default_str()
      ->check(Positive());
  command->add_option("--max-iterations", args->max_iterations,
                      "Solver iterations (default: 100 per image, 1000 with --sequence, whose problems are larger)")
      ->check(InRange(1, 100000));
  command->add_option("--depth-sigma-scale", args->depth_sigma_scale,
                      "Scale of the depth model's sigma for detections without their own (the "
                      "model is a monocular detector's; use ~0.1 for LiDAR-accurate boxes)")
      ->check(Positive());
  command->add_flag("--no-depth-samples", args->no_depth_samples,
                    "Ignore the sidecars' 49 depth samples (one Gaussian per object)");
  command->add_flag("--overwrite", args->overwrite,
                    "Write into output directories even when they hold files this command did not "
                    "write (those are kept; files of the same name are replaced)");
}

geometry::RefineOptions MakeRefineOptions(const RefineArgs& args) {
  using geometry::ParseRefineTerm;
  geometry::RefineOptions o;
  for (const std::string& name : args.enable) o.term(ParseRefineTerm(name)).enabled = true;
  for (const std::string& name : args.disable) o.term(ParseRefineTerm(name)).enabled = false;
  for (const std::string& item : args.sigmas) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw Error("--sigma: expected TERM=VALUE, got '" + item + "'");
    double value = 0;
    try {
      size_t used = 0;
      value = std::stod(item.substr(eq + 1), &used);
      if (used != item.size() - eq - 1) throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw Error("--sigma: '" + item.substr(eq + 1) + "' is not a number");
    }
    o.term(ParseRefineTerm(item.substr(0, eq))).sigma = value;
  }
  if (args.loss == "huber") o.loss = geometry::RobustLoss::kHuber;
  else if (args.loss == "cauchy") o.loss = geometry::RobustLoss::kCauchy;
  else if (args.loss == "none") o.loss = geometry::RobustLoss::kNone;
  else throw Error("--loss: expected huber, cauchy or none, got '" + args.loss + "'");
  o.loss_scale = args.loss_scale;
  o.max_iterations = args.max_iterations > 0 ? args.max_iterations : args.sequence ? 1000 : 100;
  o.num_threads = args.threads;
  o.use_depth_samples = !args.no_depth_samples;
  o.depth_sigma_scale = args.depth_sigma_scale;
  if (const std::string problem = o.Validate(); !problem.empty()) throw Error(problem);
  return o;
}

namespace {

// `monolss detect`'s output for one's own images or video: DET_DIR/camera.txt and
// DET_DIR/image_sizes.txt (the frames, in order).
std::string OwnCameraFile(const RefineArgs& args, const char* name) {
  const std::string path = args.det_dir + "/" + name;
  if (!fs::exists(path)) {
    throw Error("--det-dir " + args.det_dir + " has no " + name + ": without --kitti-root, --det-dir must be what "
                "`monolss detect` wrote for --image, --images or --video (with camera.txt and image_sizes.txt)");
  }
  return path;
}

}  // namespace

std::vector<geometry::RefineInput> LoadRefineInputs(const RefineArgs& args) {
  const bool own_camera = args.kitti_root.empty();
  if (args.window >= 0 && !args.sequence) throw Error("--window goes with --sequence");
  if (own_camera && !args.split.empty()) throw Error("--split goes with --kitti-root");
  if (!own_camera && args.split.empty()) throw Error("--kitti-root needs --split");
  std::optional<KittiRoot> root;
  std::optional<Calibration> camera;
  std::vector<std::string> ids;
  std::string sizes_file = args.image_sizes;
  if (own_camera) {
    camera = ReadCalibrationFile(OwnCameraFile(args, "camera.txt"));
    if (sizes_file.empty()) sizes_file = OwnCameraFile(args, "image_sizes.txt");
  } else {
    root.emplace(args.kitti_root);
    ids = root->ReadSplit(args.split);
    if (ids.empty()) throw Error(root->SplitPath(args.split) + ": no frames");
    if (sizes_file.empty() && fs::exists(root->PartDir(KittiPart::kTraining) + "/image_sizes.txt")) {
      sizes_file = root->PartDir(KittiPart::kTraining) + "/image_sizes.txt";
    }
  }
  std::map<std::string, std::pair<int, int>> sizes;
  if (!sizes_file.empty()) sizes = ReadImageSizes(sizes_file);
  if (own_camera) {
    for (const auto& entry : sizes) ids.push_back(entry.first);
    if (ids.empty()) throw Error(sizes_file + ": no frames");
  }

  std::vector<geometry::RefineInput> inputs(ids.size());
  std::vector<std::string> problems(ids.size());
  std::vector<char> has_sidecar(ids.size(), 0);
  ParallelFor(static_cast<int>(ids.size()), args.threads, [&](int i) {
    const std::string& id = ids[i];
    geometry::RefineInput& in = inputs[i];
    in.id = id;
    try {
      const std::string txt = args.det_dir + "/" + id + ".txt";
      if (!fs::exists(txt)) throw Error(txt + ": missing result file for frame " + id);
      const std::string sidecar = args.sidecar_dir.empty() ? SidecarPath(txt)
                                                           : args.sidecar_dir + "/" + id + ".json";
      has_sidecar[i] = fs::exists(sidecar);
      if (!has_sidecar[i] && !args.sidecar_dir.empty()) {
        throw Error(sidecar + ": missing sidecar for frame " + id + " (every frame needs one in --sidecar-dir)");
      }
      in.detections = ReadDetections(txt, sidecar);
      in.P2 = camera ? camera->P2() : ReadCalibrationFile(root->CalibPath(id)).P2();
      auto size = root ? ImageSize(root->ImagePath(id)) : std::nullopt;
      if (!size) {
        const auto it = sizes.find(id);
        if (it == sizes.end()) {
          throw Error("frame " + id + ": no image and no entry in " +
                      (sizes_file.empty() ? std::string("an --image-sizes file") : sizes_file));
        }
        size = it->second;
      }
      in.width = size->first, in.height = size->second;
    } catch (const Error& e) {
      problems[i] = e.what();
    }
  });
  for (const std::string& p : problems) {
    if (!p.empty()) throw Error(p);
  }
  WarnAboutMissingSidecars(ids, has_sidecar);
  return inputs;
}

RefineRun RunRefiner(const geometry::Refiner& refiner, const std::vector<geometry::RefineInput>& inputs,
                     bool sequence, int window) {
  const auto start = std::chrono::steady_clock::now();
  RefineRun run;
  if (!sequence) {
    run.refined = refiner.RefineImages(inputs, &run.summaries);
  } else {
    // A recording = the frames with one calibration; each is one problem.
    std::vector<std::vector<int>> groups;
    std::vector<ProjectionMatrix> keys;
    for (size_t i = 0; i < inputs.size(); ++i) {
      size_t g = 0;
      while (g < keys.size() && keys[g] != inputs[i].P2) ++g;
      if (g == keys.size()) keys.push_back(inputs[i].P2), groups.emplace_back();
      groups[g].push_back(static_cast<int>(i));
    }
    if (window > 0) {  // consecutive windows of each recording
      std::vector<std::vector<int>> windows;
      for (const std::vector<int>& group : groups) {
        for (size_t at = 0; at < group.size(); at += window) {
          windows.emplace_back(group.begin() + at, group.begin() + std::min(group.size(), at + window));
        }
      }
      groups = windows;
    }
    run.refined.resize(inputs.size());
    run.summaries.resize(groups.size());
    ParallelFor(static_cast<int>(groups.size()), refiner.options().num_threads, [&](int g) {
      std::vector<geometry::RefineInput> part;
      for (int i : groups[g]) part.push_back(inputs[i]);
      auto refined = refiner.RefineSequence(part, &run.summaries[g]);
      for (size_t k = 0; k < groups[g].size(); ++k) run.refined[groups[g][k]] = std::move(refined[k]);
    });
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

std::string FormatRefineCounts(const RefineRun& run, size_t num_images) {
  using geometry::ObjectOutcome;
  auto count = [&](ObjectOutcome outcome) {
    int n = 0;
    for (const auto& s : run.summaries) n += s.Count(outcome);
    return n;
  };
  size_t total = 0;
  for (const auto& s : run.summaries) total += s.objects.size();
  return fmt::format(
      "{} objects in {} images: {} refined, kept as given: {} not refinable, {} cost rose, {} not "
      "converged, {} not finite; {:.2f} ms per image",
      total, num_images, count(ObjectOutcome::kRefined), count(ObjectOutcome::kNotRefinable),
      count(ObjectOutcome::kKeptCostRose), count(ObjectOutcome::kKeptNoConvergence),
      count(ObjectOutcome::kKeptNotFinite), num_images ? 1000 * run.seconds / num_images : 0.0);
}

void WriteRefined(const std::string& out_dir, const std::vector<geometry::RefineInput>& inputs,
                  const RefineRun& run) {
  fs::create_directories(out_dir);
  ParallelFor(static_cast<int>(inputs.size()), 0,
              [&](int i) { WriteDetections(out_dir, inputs[i].id, run.refined[i], kRefinedDecimals); });
}

}  // namespace monolss::apps
