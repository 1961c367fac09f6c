#include "monolss/core/image_io.h"
#include "monolss/core/synth/synth_predictions.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>


#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/parallel.h"
#include "monolss/core/synth/synth_scene.h"

namespace monolss::synth {
namespace {

class Predictor {
 public:
  Predictor(const Calibration& calib, int width, int height, uint64_t seed,
            const SynthPredictionOptions& options)
      : calib_(calib), width_(width), height_(height), rng_(seed), options_(options) {}

  std::vector<Detection> Run(const std::vector<KittiObject>& ground_truth) {
    std::vector<Detection> detections;
    for (const KittiObject& gt : ground_truth) {
      if (gt.type == "DontCare" || gt.type == "Misc" || gt.type == "Tram") continue;
      if (Chance(MissProbability(gt))) continue;
      if (std::optional<Detection> d = Detect(gt)) detections.push_back(*d);
    }
    const int false_positives =
        std::poisson_distribution<int>(options_.false_positives_per_frame)(rng_);
    for (int k = 0; k < false_positives; ++k) {
      if (std::optional<Detection> d = FalsePositive()) detections.push_back(*d);
    }
    std::stable_sort(detections.begin(), detections.end(), [](const Detection& a, const Detection& b) {
      return *a.object.score > *b.object.score;
    });
    return detections;
  }

 private:
  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double Normal(double sd = 1) { return std::normal_distribution<double>(0, sd)(rng_); }
  bool Chance(double p) { return Uniform(0, 1) < p; }

  static double MissProbability(const KittiObject& gt) {
    const double z = gt.box3d.z, h = gt.box.Height();
    double p = 0.04 + 0.12 * std::max(0, gt.occluded) + 0.3 * std::max(0.0, gt.truncated) +
               0.25 * (z / 70) * (z / 70);
    if (h < 25) p += 0.2;
    return std::clamp(p, 0.0, 0.95);
  }

  std::optional<Detection> Detect(const KittiObject& gt) {
    const eval::DepthErrorModel& model = options_.depth;
    const double z = gt.box3d.z;
    const double sigma = std::max(0.05, model.Sigma(z));
    // 10% outliers three times wider; the mixture's robust sigma (1.4826 x MAD) is 1.0815 times
    // its core's, so the core is scaled down to reproduce the fitted robust sigma.
    const double t = (Chance(0.1) ? Normal(3) : Normal()) / 1.0815;
    const double error = model.Bias(z) + sigma * t;
    const double z_det = std::max(1.0, z + error);

    Detection d;
    KittiObject& o = d.object;
    o = gt;
    o.truncated = -1;
    o.occluded = -1;
    if (Chance(0.03)) o.type = ConfusedType(gt.type);
    Box3D& b = o.box3d;
    b.h *= 1 + Normal(0.05);
    b.w *= 1 + Normal(0.05);
    b.l *= 1 + Normal(0.05);
    // The 3D centre moves along its viewing ray; the keypoint it projects to (a regressed pixel
    // offset in a real detector) is off by a Gaussian of 1.5 px sideways.
    const double scale = z_det / z;
    const double centre_y = (gt.box3d.y - gt.box3d.h / 2) * scale;
    b.x = gt.box3d.x * scale + Normal(1.5) * z_det / calib_.P2()(0, 0);
    b.z = z_det;
    b.y = centre_y + b.h / 2;
    b.ry = WrapAngle(gt.box3d.ry + Normal(0.08) + (Chance(0.04) ? M_PI : 0));
    o.alpha = AlphaFromRotationY(b.ry, b.x, b.z);
    const double jitter = std::max(1.0, 0.03 * gt.box.Height());
    o.box = Box2D{std::clamp(gt.box.x1 + Normal(jitter), 0.0, width_ - 1.0),
                  std::clamp(gt.box.y1 + Normal(jitter), 0.0, height_ - 1.0),
                  std::clamp(gt.box.x2 + Normal(jitter), 0.0, width_ - 1.0),
                  std::clamp(gt.box.y2 + Normal(jitter), 0.0, height_ - 1.0)};
    if (!(o.box.x2 - o.box.x1 >= 1 && o.box.y2 - o.box.y1 >= 1)) return std::nullopt;
    const double quality = std::exp(-0.5 * (error - model.Bias(z)) * (error - model.Bias(z)) /
                                    (sigma * sigma));
    o.score = std::clamp(0.2 + 0.55 * quality + 0.2 * (1 - std::max(0.0, gt.truncated)) -
                             0.08 * std::max(0, gt.occluded) + Normal(0.06),
                         0.01, 0.99);
    // The network's own uncertainty: correlated with the actual error, noisy.
    const double predicted_sigma =
        std::sqrt(0.5 * sigma * sigma + 0.5 * error * error) * std::exp(Normal(0.25));
    d.depth = z_det;
    d.depth_sigma = predicted_sigma;
    d.samples = Samples(z_det, predicted_sigma);
    return d;
  }

  DepthSamples Samples(double depth, double sigma) {
    DepthSamples s;
    const int selected = std::uniform_int_distribution<int>(0, kNumDepthSamples - 1)(rng_);
    double logits[kNumDepthSamples], total = 0, max_logit = -1e9;
    for (int i = 0; i < kNumDepthSamples; ++i) {
      logits[i] = 1.5 * Normal() + (i == selected ? 4.0 : 0.0);
      max_logit = std::max(max_logit, logits[i]);
    }
    for (int i = 0; i < kNumDepthSamples; ++i) total += std::exp(logits[i] - max_logit);
    for (int i = 0; i < kNumDepthSamples; ++i) {
      s.selection[i] = std::exp(logits[i] - max_logit) / total;
      const bool chosen = i == selected || logits[i] == max_logit;
      s.depth[i] = chosen ? depth : std::max(0.5, depth + Normal(0.7 * sigma));
      s.sigma[i] = chosen ? sigma : sigma * std::exp(Normal(0.3));
    }
    return s;
  }

  std::optional<Detection> FalsePositive() {
    Detection d;
    KittiObject& o = d.object;
    o.type = "Car";
    o.truncated = -1;
    o.occluded = -1;
    o.box3d = Box3D{1.5, 1.6, 3.9, Uniform(-15, 15), 1.65, Uniform(5, 60), Uniform(-M_PI, M_PI)};
    const std::optional<Box2D> box = ProjectedImageBox(o.box3d, calib_.P2(), width_, height_);
    if (!box || box->Height() < 10) return std::nullopt;
    o.box = *box;
    o.alpha = AlphaFromRotationY(o.box3d.ry, o.box3d.x, o.box3d.z);
    o.score = Uniform(0.02, 0.45);
    d.depth = o.box3d.z;
    d.depth_sigma = std::max(0.05, options_.depth.Sigma(o.box3d.z)) * 2;
    d.samples = Samples(d.depth, d.depth_sigma);
    return d;
  }

  static std::string ConfusedType(const std::string& type) {
    if (type == "Car") return "Van";
    if (type == "Van") return "Car";
    if (type == "Pedestrian") return "Cyclist";
    if (type == "Cyclist") return "Pedestrian";
    return type;
  }

  const Calibration& calib_;
  const int width_, height_;
  std::mt19937_64 rng_;
  const SynthPredictionOptions& options_;
};

}  // namespace

std::vector<Detection> SynthesizeDetections(const std::vector<KittiObject>& ground_truth,
                                            const Calibration& calib, int width, int height,
                                            const std::string& frame_id,
                                            const SynthPredictionOptions& options) {
  uint64_t id_hash = 1469598103934665603ULL;  // FNV-1a: the same on every platform
  for (unsigned char c : frame_id) id_hash = (id_hash ^ c) * 1099511628211ULL;
  Predictor predictor(calib, width, height, FrameSeed(options.seed, 0, id_hash), options);
  return predictor.Run(ground_truth);
}

SynthPredictionSummary WriteSynthPredictions(const std::string& kitti_root,
                                             const std::string& split, const std::string& out_dir,
                                             const SynthPredictionOptions& options) {
  const KittiRoot root(kitti_root);
  const std::vector<std::string> ids = root.ReadSplit(split);
  const std::string sizes_path = root.ImageSizesPath();
  const ImageSizes sizes = std::filesystem::exists(sizes_path) ? ReadImageSizes(sizes_path) : ImageSizes{};
  EnsureDirectory(out_dir);
  std::atomic<int> detections{0};
  ParallelFor(static_cast<int>(ids.size()), options.num_threads, [&](int i) {
    const std::string& id = ids[i];
    const auto [width, height] = FrameSize(&root, id, sizes, sizes_path);
    const std::vector<Detection> frame = SynthesizeDetections(
        ReadLabelFile(root.LabelPath(id)), ReadCalibrationFile(root.CalibPath(id)), width, height,
        id, options);
    WriteDetections(out_dir, id, frame);
    detections += static_cast<int>(frame.size());
  });
  return {static_cast<int>(ids.size()), detections};
}

}  // namespace monolss::synth
