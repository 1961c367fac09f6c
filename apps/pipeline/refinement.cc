#include "monolss/apps/pipeline/refinement.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "monolss/apps/pipeline/own_frames.h"
#include "monolss/core/calibration.h"
#include "monolss/core/error.h"
#include "monolss/core/image_sizes.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/output_set.h"
#include "monolss/core/parallel.h"

namespace monolss::pipeline {
namespace fs = std::filesystem;

geometry::RefineOptions RefineSettings::RefinerOptions() const {
  using geometry::ParseRefineTerm;
  geometry::RefineOptions o;
  for (const std::string& name : enable) o.term(ParseRefineTerm(name)).enabled = true;
  for (const std::string& name : disable) o.term(ParseRefineTerm(name)).enabled = false;
  std::set<geometry::RefineTerm> given;
  for (const auto& [name, sigma] : sigmas) {
    const geometry::RefineTerm term = ParseRefineTerm(name);
    if (!given.insert(term).second) throw Error("--sigma: the term '" + name + "' is given twice");
    o.term(term).sigma = sigma;
  }
  if (loss == "huber") o.loss = geometry::RobustLoss::kHuber;
  else if (loss == "cauchy") o.loss = geometry::RobustLoss::kCauchy;
  else if (loss == "none") o.loss = geometry::RobustLoss::kNone;
  else throw Error("--loss: expected huber, cauchy or none, got '" + loss + "'");
  if (max_iterations < 0 || max_iterations > 100000) {
    throw Error("--max-iterations: expected 1..100000 (or 0 for the default), got " + std::to_string(max_iterations));
  }
  if (threads < 0) throw Error("--threads: expected 0 (one per core) or more, got " + std::to_string(threads));
  if (window < -1) throw Error("--window: expected 0 or more, got " + std::to_string(window));
  if (window >= 0 && !sequence) throw Error("--window goes with --sequence");
  o.loss_scale = loss_scale;
  o.max_iterations = max_iterations > 0 ? max_iterations : sequence ? 1000 : 100;
  o.num_threads = threads;
  o.use_depth_samples = use_depth_samples;
  o.depth_sigma_scale = depth_sigma_scale;
  if (const std::string problem = o.Validate(); !problem.empty()) throw Error(problem);
  return o;
}

int RefineSettings::WindowFor(bool kitti_root) const { return window >= 0 ? window : kitti_root ? 0 : 30; }

void RefineFiles::Declare(RunPaths* paths) const {
  paths->Input("--det-dir", det_dir).Input("--sidecar-dir", sidecar_dir).Input("--image-sizes", image_sizes);
  if (kitti_root.empty()) return;
  const KittiRoot root(kitti_root);
  paths->Input("--split", root.SplitPath(split))
      .Input("the labels of --kitti-root", root.LabelDir())
      .Input("the calibrations of --kitti-root", root.CalibDir())
      .Input("the images of --kitti-root", root.ImageDir())
      .Input("the image sizes of --kitti-root", root.ImageSizesPath());
}

namespace {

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

void CheckSources(const RefineFiles& files) {
  const bool own_frames = files.kitti_root.empty();
  if (files.det_dir.empty()) throw Error("--det-dir is required");
  if (own_frames && !files.split.empty()) throw Error("--split goes with --kitti-root");
  if (!own_frames && files.split.empty()) throw Error("--kitti-root needs --split");
}

}  // namespace

std::vector<geometry::RefineInput> LoadRefineInputs(const RefineFiles& files, int threads) {
  CheckSources(files);
  std::optional<KittiRoot> root;
  std::optional<Calibration> camera;  // one's own frames: one camera for all
  std::vector<std::string> ids;
  std::string sizes_file = files.image_sizes;
  if (files.kitti_root.empty()) {
    camera = ReadCalibrationFile(OwnFramesFile(files.det_dir, kOwnCameraFile));
    if (sizes_file.empty()) sizes_file = OwnFramesFile(files.det_dir, kImageSizesFile);
  } else {
    root.emplace(files.kitti_root);
    ids = root->ReadSplit(files.split);
    if (ids.empty()) throw Error(root->SplitPath(files.split) + ": no frames");
    if (sizes_file.empty() && fs::exists(root->ImageSizesPath())) sizes_file = root->ImageSizesPath();
  }
  const ImageSizes sizes = sizes_file.empty() ? ImageSizes{} : ReadImageSizes(sizes_file);
  if (camera) {
    for (const auto& entry : sizes) ids.push_back(entry.first);
    if (ids.empty()) throw Error(sizes_file + ": no frames");
  }

  std::vector<geometry::RefineInput> inputs(ids.size());
  std::vector<std::string> problems(ids.size());
  std::vector<char> has_sidecar(ids.size(), 0);
  ParallelFor(static_cast<int>(ids.size()), threads, [&](int i) {
    const std::string& id = ids[i];
    geometry::RefineInput& in = inputs[i];
    in.id = id;
    try {
      const std::string txt = files.det_dir + "/" + id + ".txt";
      if (!fs::exists(txt)) throw Error(txt + ": missing result file for frame " + id);
      const std::string sidecar =
          files.sidecar_dir.empty() ? SidecarPath(txt) : files.sidecar_dir + "/" + id + ".json";
      has_sidecar[i] = fs::exists(sidecar);
      if (!has_sidecar[i] && !files.sidecar_dir.empty()) {
        throw Error(sidecar + ": missing sidecar for frame " + id + " (every frame needs one in --sidecar-dir)");
      }
      in.detections = ReadDetections(txt, sidecar);
      in.P2 = camera ? camera->P2() : ReadCalibrationFile(root->CalibPath(id)).P2();
      std::tie(in.width, in.height) = FrameSize(root ? &*root : nullptr, id, sizes, sizes_file);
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

namespace {

// A recording = the frames with one calibration, in order; with a window, consecutive windows
// of each.
std::vector<std::vector<int>> Problems(const std::vector<geometry::RefineInput>& inputs, int window) {
  std::vector<std::vector<int>> groups;
  std::vector<ProjectionMatrix> keys;
  for (size_t i = 0; i < inputs.size(); ++i) {
    size_t g = 0;
    while (g < keys.size() && keys[g] != inputs[i].P2) ++g;
    if (g == keys.size()) keys.push_back(inputs[i].P2), groups.emplace_back();
    groups[g].push_back(static_cast<int>(i));
  }
  if (window <= 0) return groups;
  std::vector<std::vector<int>> windows;
  for (const std::vector<int>& group : groups) {
    for (size_t at = 0; at < group.size(); at += window) {
      windows.emplace_back(group.begin() + at, group.begin() + std::min(group.size(), at + window));
    }
  }
  return windows;
}

}  // namespace

RefineRun RefineFrames(const geometry::Refiner& refiner, const std::vector<geometry::RefineInput>& inputs,
                       const RefineSettings& settings, bool kitti_root) {
  const auto start = std::chrono::steady_clock::now();
  RefineRun run;
  if (!settings.sequence) {
    run.refined = refiner.RefineImages(inputs, &run.summaries);
  } else {
    const std::vector<std::vector<int>> problems = Problems(inputs, settings.WindowFor(kitti_root));
    run.refined.resize(inputs.size());
    run.summaries.resize(problems.size());
    ParallelFor(static_cast<int>(problems.size()), refiner.options().num_threads, [&](int g) {
      std::vector<geometry::RefineInput> part;
      for (int i : problems[g]) part.push_back(inputs[i]);
      auto refined = refiner.RefineSequence(part, &run.summaries[g]);
      for (size_t k = 0; k < problems[g].size(); ++k) run.refined[problems[g][k]] = std::move(refined[k]);
    });
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

std::string RefineRun::BriefReport() const {
  geometry::RefineSummary all;
  for (const geometry::RefineSummary& s : summaries) all.objects.insert(all.objects.end(), s.objects.begin(), s.objects.end());
  const size_t images = refined.size();
  return fmt::format("{} images, {}; {:.2f} ms per image", images, all.BriefReport(),
                     images ? 1000 * seconds / images : 0.0);
}

void WriteRefined(const std::string& dir, const std::vector<geometry::RefineInput>& inputs, const RefineRun& run) {
  fs::create_directories(dir);
  ParallelFor(static_cast<int>(inputs.size()), 0,
              [&](int i) { WriteDetections(dir, inputs[i].id, run.refined[i], kRefinedDecimals); });
}

void RefinementOptions::Validate() const {
  CheckSources(files);
  settings.RefinerOptions();
}

Refinement RunRefinement(const RefinementOptions& options) {
  options.Validate();
  RunPaths paths;
  options.files.Declare(&paths);
  paths.OutputDir("--out", options.out_dir).Check();
  const geometry::Refiner refiner(options.settings.RefinerOptions());
  std::optional<OutputSet> out;
  if (!options.out_dir.empty()) out.emplace("--out", options.out_dir, "refine", options.overwrite);
  Refinement result;
  result.inputs = LoadRefineInputs(options.files, options.settings.threads);
  result.run = RefineFrames(refiner, result.inputs, options.settings, !options.files.kitti_root.empty());
  if (out) {
    WriteRefined(out->path(), result.inputs, result.run);
    out->Commit();
  }
  return result;
}

}  // namespace monolss::pipeline
