#include "core/example_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/atomic_file.h"
#include "core/calibration.h"
#include "core/iou.h"
#include "core/kitti_label.h"

namespace monolss {
namespace {

constexpr int kImageWidth = 1242, kImageHeight = 375;

// KITTI's 2011_09_26 left colour camera (P2 of its calibration files).
Calibration ExampleCalibration() {
  Calibration calib;
  ProjectionMatrix p2;
  p2 << 721.5377, 0, 609.5593, 44.85728, 0, 721.5377, 172.854, 0.2163791, 0, 0, 1, 0.002745884;
  for (int i = 0; i < 4; ++i) {
    calib.P[i] = p2;
    calib.has_P[i] = true;
  }
  calib.P[0].col(3).setZero();
  calib.has_R0_rect = true;
  return calib;
}

struct ClassPrior {
  const char* name;
  double probability;
  double h, w, l;  // mean dimensions, metres
};

// Roughly KITTI's class frequencies and mean sizes.
const ClassPrior kPriors[] = {{"Car", 0.72, 1.53, 1.63, 3.88},
                              {"Pedestrian", 0.14, 1.76, 0.66, 0.84},
                              {"Cyclist", 0.08, 1.74, 0.60, 1.76},
                              {"Van", 0.06, 2.21, 1.90, 5.08}};

const ClassPrior& DrawClass(std::mt19937& rng) {
  double u = std::uniform_real_distribution<double>(0, 1)(rng);
  for (const ClassPrior& prior : kPriors) {
    if ((u -= prior.probability) <= 0) return prior;
  }
  return kPriors[0];
}

std::vector<KittiObject> DrawScene(std::mt19937& rng, const Calibration& calib) {
  std::uniform_real_distribution<double> uniform(0, 1);
  std::normal_distribution<double> normal(0, 1);
  std::vector<KittiObject> objects;
  const int wanted = 2 + static_cast<int>(uniform(rng) * 8);
  for (int attempt = 0; attempt < 60 && static_cast<int>(objects.size()) < wanted; ++attempt) {
    const ClassPrior& prior = DrawClass(rng);
    KittiObject o;
    o.type = prior.name;
    Box3D& b = o.box3d;
    b.h = prior.h * (1 + 0.06 * normal(rng));
    b.w = prior.w * (1 + 0.06 * normal(rng));
    b.l = prior.l * (1 + 0.08 * normal(rng));
    b.z = 5 + 55 * uniform(rng);
    b.x = (uniform(rng) - 0.5) * (0.9 * b.z + 4);
    b.y = 1.65 + 0.05 * normal(rng);
    const bool along_road = uniform(rng) < 0.8;
    b.ry = WrapAngle((along_road ? (uniform(rng) < 0.5 ? -M_PI / 2 : M_PI / 2) : 0) +
                     0.2 * normal(rng));
    bool collides = false;
    for (const KittiObject& other : objects) collides = collides || IouBev(b, other.box3d) > 0;
    if (collides) continue;
    const std::optional<Box2D> box =
        ProjectedImageBox(b, calib.P2(), kImageWidth, kImageHeight);
    const std::optional<Box2D> unclipped = ProjectedImageBox(b, calib.P2(), 1 << 20, 1 << 20);
    if (!box || !unclipped || box->Width() < 2 || box->Height() < 2) continue;
    o.box = *box;
    const double full_area = unclipped->Width() * unclipped->Height();
    o.truncated = std::clamp(1 - box->Width() * box->Height() / full_area, 0.0, 1.0);
    o.occluded = uniform(rng) < 0.6 ? 0 : (uniform(rng) < 0.7 ? 1 : 2);
    o.alpha = AlphaFromRotationY(b.ry, b.x, b.z);
    objects.push_back(o);
  }
  return objects;
}

// Detector-like output: depth error growing with distance, box jitter, misses, false positives.
std::vector<KittiObject> DrawDetections(std::mt19937& rng, const Calibration& calib,
                                        const std::vector<KittiObject>& gt) {
  std::uniform_real_distribution<double> uniform(0, 1);
  std::normal_distribution<double> normal(0, 1);
  std::vector<KittiObject> dets;
  for (const KittiObject& g : gt) {
    const double z = g.box3d.z;
    if (uniform(rng) < 0.05 + 0.1 * g.occluded + z / 200) continue;  // missed
    KittiObject d = g;
    const double depth_error = (0.01 + 0.0012 * z) * z * normal(rng);
    d.box3d.z = std::max(1.0, z + depth_error);
    d.box3d.x = g.box3d.x * d.box3d.z / z;
    d.box3d.ry = WrapAngle(g.box3d.ry + 0.1 * normal(rng));
    d.box3d.h *= 1 + 0.05 * normal(rng);
    d.box3d.w *= 1 + 0.05 * normal(rng);
    d.box3d.l *= 1 + 0.05 * normal(rng);
    const double jitter = 0.04 * g.box.Height();
    d.box = Box2D{g.box.x1 + jitter * normal(rng), g.box.y1 + jitter * normal(rng),
                  g.box.x2 + jitter * normal(rng), g.box.y2 + jitter * normal(rng)};
    d.alpha = AlphaFromRotationY(d.box3d.ry, d.box3d.x, d.box3d.z);
    d.truncated = 0;
    d.occluded = 0;
    const double quality = std::exp(-std::fabs(depth_error) / 2);
    d.score = std::clamp(0.3 + 0.6 * quality + 0.1 * normal(rng), 0.01, 0.99);
    dets.push_back(d);
  }
  const int false_positives = static_cast<int>(uniform(rng) * 3);
  for (int k = 0; k < false_positives; ++k) {
    KittiObject d;
    d.type = "Car";
    d.box3d = Box3D{1.5, 1.6, 3.9, (uniform(rng) - 0.5) * 30, 1.65, 8 + 50 * uniform(rng),
                    (uniform(rng) - 0.5) * 2 * M_PI};
    const std::optional<Box2D> box =
        ProjectedImageBox(d.box3d, calib.P2(), kImageWidth, kImageHeight);
    if (!box) continue;
    d.box = *box;
    d.alpha = AlphaFromRotationY(d.box3d.ry, d.box3d.x, d.box3d.z);
    d.score = 0.05 + 0.4 * uniform(rng);
    dets.push_back(d);
  }
  return dets;
}

}  // namespace

ExampleDatasetPaths WriteExampleDataset(const std::string& out_dir,
                                        const ExampleDatasetOptions& options) {
  ExampleDatasetPaths paths;
  paths.root = out_dir + "/kitti";
  paths.split_path = paths.root + "/ImageSets/val.txt";
  paths.results_dir = out_dir + "/results/data";
  for (const std::string& dir : {paths.root + "/training/label_2", paths.root + "/training/calib",
                                 paths.root + "/ImageSets", paths.results_dir}) {
    EnsureDirectory(dir);
  }
  std::mt19937 rng(options.seed);
  const Calibration calib = ExampleCalibration();
  std::string split;
  for (int f = 0; f < options.num_frames; ++f) {
    char id[16];
    std::snprintf(id, sizeof(id), "%06d", f);
    const std::vector<KittiObject> gt = DrawScene(rng, calib);
    WriteLabelFile(paths.root + "/training/label_2/" + id + ".txt", gt);
    WriteCalibrationFile(paths.root + "/training/calib/" + id + ".txt", calib);
    WriteLabelFile(paths.results_dir + "/" + id + ".txt", DrawDetections(rng, calib, gt), 4);
    split += std::string(id) + "\n";
  }
  WriteFileAtomically(paths.split_path, split);
  return paths;
}

}  // namespace monolss
