// The torch-free parts of training: HTL weights, the learning-rate schedule, the config file,
// and the target encoding rules.
#include <cmath>

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "monolss/core/kitti_label.h"
#include "monolss/nn/train/data/htl.h"
#include "monolss/nn/train/data/lr_schedule.h"
#include "monolss/nn/detect/preprocess.h"
#include "monolss/nn/train/data/train_config.h"
#include "monolss/nn/train/data/train_targets.h"

namespace monolss::train {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(LrSchedule, OfficialWarmupAndDecaysLandAfterTheWarmupOffset) {
  const LrSchedule s;
  const double warmup[] = {1e-5, 1.0453e-4, 3.5204e-4, 6.5796e-4, 9.0547e-4};
  for (int e = 0; e < 5; ++e) EXPECT_NEAR(s.At(e), warmup[e], 1e-8) << e;
  EXPECT_DOUBLE_EQ(s.At(5), 1e-3);
  EXPECT_DOUBLE_EQ(s.At(244), 1e-3);
  EXPECT_NEAR(s.At(245), 1e-4, 1e-12);
  EXPECT_NEAR(s.At(364), 1e-4, 1e-12);
  EXPECT_NEAR(s.At(365), 1e-5, 1e-13);
  EXPECT_NEAR(s.At(485), 1e-6, 1e-14);
  LrSchedule no_warmup;
  no_warmup.warmup = false;
  EXPECT_DOUBLE_EQ(no_warmup.At(0), 1e-3);
  EXPECT_NEAR(no_warmup.At(240), 1e-4, 1e-12);
}

TermValues Losses(double two_d, double other) { return {1, two_d, two_d, other, other, other, other}; }

TEST(Htl, DependentTermsStartAtZeroAndFollowTheirParentsProgress) {
  HierarchicalTaskLearning htl(5, 140);
  // Epochs 0-4: not enough statistics; seg and the 2D terms weigh 1, the rest 0.
  for (int e = 0; e < 5; ++e) {
    const TermValues w = htl.ComputeWeights(Losses(10 - e, 5), e);
    EXPECT_EQ(w, (TermValues{1, 1, 1, 0, 0, 0, 0})) << e;
  }
  // The 2D losses keep falling at the same rate: c = 0 and the weight is the time (epoch-5)/135.
  TermValues w = htl.ComputeWeights(Losses(5, 5), 5);
  EXPECT_EQ(w[3], 0.0);  // time 0
  w = htl.ComputeWeights(Losses(4, 5), 32);
  EXPECT_NEAR(w[static_cast<int>(3)], 27.0 / 135, 1e-12);
  // Depth also depends on size3d, which has stopped changing (c = 1): its factor stays 1 while
  // the 2D parents are still learning, so depth is weighted like the 3D terms.
  EXPECT_NEAR(w[6], 27.0 / 135, 1e-12);
}

TEST(Htl, TermsWhoseParentsHaveConvergedGetFullWeight) {
  HierarchicalTaskLearning htl(5, 140);
  for (int e = 0; e < 5; ++e) htl.ComputeWeights(Losses(10 - e, 5), e);  // init_diff from falling losses
  for (int e = 5; e < 12; ++e) htl.ComputeWeights(Losses(3, 5), e);      // then flat: mean_diff -> 0
  const TermValues w = htl.ComputeWeights(Losses(3, 5), 12);
  for (int t = 3; t < 7; ++t) EXPECT_NEAR(w[t], 1.0, 1e-12) << t;  // time^(1 - 1) = 1
  EXPECT_EQ(htl.past.size(), 5u);
  EXPECT_TRUE(htl.has_init);
}

TEST(Htl, WeightsStayInZeroOneWhenAParentFallsFasterThanAtTheStart) {
  HierarchicalTaskLearning htl(5, 140);
  for (int e = 0; e < 5; ++e) htl.ComputeWeights(Losses(10 - 0.01 * e, 5), e);  // a slow start
  htl.ComputeWeights(Losses(9, 5), 5);
  const TermValues w = htl.ComputeWeights(Losses(5, 5), 6);  // then a drop 100x faster
  for (int t = 0; t < 7; ++t) {
    EXPECT_GE(w[t], 0.0) << t;
    EXPECT_LE(w[t], 1.0) << t;
  }
}

TEST(TrainConfig, ReadsTheOfficialLayoutAndRejectsUnknownKeys) {
  const std::string yaml =
      "dataset:\n  type: 'kitti'\n  data_dir: '/root/kitti'\n  batch_size: 8\n  random_flip: 0\n"
      "  random_crop: 0\n  mixup: 0\n  writelist: ['Car','Pedestrian','Cyclist']\n  eval_cls: ['Car', 'Cyclist']\n"
      "optimizer:\n  type: 'adam'\n  lr: 0.0005\n  weight_decay: 0.00001\n"
      "lr_scheduler:\n  warmup: True\n  decay_rate: 0.1\n  decay_list: [90, 120]\n"
      "trainer:\n  max_epoch: 150\n  log_dir: 'logs/'\nlss:\n  start_epoch: 50\n";
  const TrainConfig c = ParseTrainConfig(yaml, "kitti.yaml");
  EXPECT_EQ(c.batch_size, 8);
  EXPECT_DOUBLE_EQ(c.lr.lr, 0.0005);
  EXPECT_EQ(c.lr.decay_list, (std::vector<int>{90, 120}));
  EXPECT_EQ(c.max_epoch, 150);
  EXPECT_EQ(c.LssStartEpoch(), 50);
  EXPECT_EQ(c.eval_classes, (std::vector<std::string>{"Car", "Cyclist"}));
  EXPECT_EQ(c.Validate(), "");
  // Round trip through the YAML we write.
  const TrainConfig again = ParseTrainConfig(c.ToYaml(), "written");
  EXPECT_EQ(again.ToYaml(), c.ToYaml());

  try {
    ParseTrainConfig("trainer:\n  max_epochs: 5\n", "bad.yaml");
    FAIL() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml: unknown setting 'trainer.max_epochs'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseTrainConfig("trainer:\n  max_epoch: many\n", "bad.yaml"), Error);
  EXPECT_THROW(ParseTrainConfig("trainer: [1, 2\n", "bad.yaml"), Error);
  EXPECT_THROW(ParseTrainConfig("[1, 2]\n", "bad.yaml"), Error);
  EXPECT_THROW(ParseTrainConfig("trainer: 5\n", "bad.yaml"), Error);
  EXPECT_THROW(ParseTrainConfig("trainer:\n  ? [a, b]\n  : 1\n", "bad.yaml"), Error);
  EXPECT_THROW(ParseTrainConfig("lr_scheduler:\n  decay_list: {a: 1}\n", "bad.yaml"), Error);
}

TEST(TrainConfig, DefaultsAreTheOfficialRecipeAndOverridesApply) {
  TrainConfig c;
  EXPECT_EQ(c.max_epoch, 600);
  EXPECT_EQ(c.batch_size, 16);
  EXPECT_EQ(c.LssStartEpoch(), 180);  // the paper's 0.3 x epochs
  ApplyOverride("optimizer.lr=0.002", &c);
  ApplyOverride("lss.variant=paper", &c);
  EXPECT_DOUBLE_EQ(c.lr.lr, 0.002);
  EXPECT_EQ(c.lss_variant, "paper");
  EXPECT_THROW(ApplyOverride("optimizer.lr", &c), Error);
  EXPECT_THROW(ApplyOverride("nothing.here=1", &c), Error);
  ApplyOverride("lss.variant=other", &c);
  EXPECT_NE(c.Validate(), "");
}

TEST(TargetEncoding, AngleClassesAreThirtyDegreeBinsCentredOnMultiples) {
  int64_t bin = -1;
  double res = 0;
  AngleToClass(0.0, &bin, &res);
  EXPECT_EQ(bin, 0);
  EXPECT_NEAR(res, 0, 1e-12);
  AngleToClass(kPi / 6 + 0.01, &bin, &res);
  EXPECT_EQ(bin, 1);
  EXPECT_NEAR(res, 0.01, 1e-12);
  AngleToClass(-0.01, &bin, &res);  // wraps: bin 0 with a negative residual
  EXPECT_EQ(bin, 0);
  EXPECT_NEAR(res, -0.01, 1e-12);
  AngleToClass(kPi, &bin, &res);
  EXPECT_EQ(bin, 6);
}

TEST(TargetEncoding, GaussianIsMaxMergedAndClippedAtTheBorder) {
  std::vector<float> plane(10 * 8, 0.0f);
  DrawGaussian(plane.data(), 10, 8, 0, 0, 2);
  EXPECT_FLOAT_EQ(plane[0], 1.0f);
  EXPECT_NEAR(plane[1], std::exp(-1.0 / (2 * (5.0 / 6) * (5.0 / 6))), 1e-7);
  EXPECT_EQ(plane[3], 0.0f);  // beyond the radius
  plane[10 * 1 + 1] = 0.99f;
  DrawGaussian(plane.data(), 10, 8, 0, 0, 2);
  EXPECT_FLOAT_EQ(plane[11], 0.99f);  // max, not sum
  EXPECT_GT(GaussianRadius(20, 10), GaussianRadius(10, 5));
}

KittiObject Object(const std::string& type, double z, double x1 = 500, double x2 = 560) {
  KittiObject o;
  o.type = type;
  o.box = Box2D{x1, 150, x2, 200};
  o.box3d = Box3D{1.5, 1.6, 3.9, 0.5, 1.6, z, 0.3};
  return o;
}

TEST(TargetEncoding, SlotsFollowLabelLinesAndFiltersSkipObjects) {
  ProjectionMatrix p2;
  p2 << 721.5377, 0, 609.5593, 44.85728, 0, 721.5377, 172.854, 0.2163791, 0, 0, 1, 0.002745884;
  const std::array<double, 6> affine = detect::ForwardAffine(621, 187.5, 1242);
  TargetOptions options;
  FrameTargets t = EmptyTargets(options);
  std::vector<KittiObject> objects = {Object("DontCare", 20), Object("Car", 20), Object("Car", 1.5),
                                      Object("Van", 20), Object("Pedestrian", 15)};
  objects.push_back(Object("Car", 20, 5000, 5060));  // centre outside the image
  objects.back().box3d.x = 100;
  EXPECT_EQ(EncodeObjects(objects, 0, objects.size(), p2, affine, options, &t), 2);
  EXPECT_EQ(t.mask_2d[1], 1);  // slot = the label line
  EXPECT_EQ(t.cls_ids[1], 1);
  EXPECT_EQ(t.mask_2d[4], 1);
  EXPECT_EQ(t.cls_ids[4], 0);
  EXPECT_EQ(t.NumObjects(), 2);
  EXPECT_FLOAT_EQ(t.depth[1], 20.0f);
  EXPECT_NEAR(t.size_3d[1][0], 1.5 - 1.52563191462, 1e-6);
  // The heatmap peak is at the encoded index, in the object's class plane.
  const size_t plane = 320 * 96;
  EXPECT_FLOAT_EQ(t.heatmap[plane + t.indices[1]], 1.0f);
  // With class merging the Van is drawn into the Car plane without regression targets.
  options.class_merging = true;
  FrameTargets merged = EmptyTargets(options);
  EXPECT_EQ(EncodeObjects(objects, 0, objects.size(), p2, affine, options, &merged), 2);
  EXPECT_EQ(merged.mask_2d[3], 0);
}

}  // namespace
}  // namespace monolss::nn
