#include "monolss/geometry/refiner.h"

#include <cmath>

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "monolss/core/iou.h"
#include "monolss/core/synth/kitti_cameras.h"

namespace monolss::geometry {
namespace {

constexpr int kWidth = 1242, kHeight = 375;

const ProjectionMatrix& P2() { return synth::KittiCameras().front().calib.P2(); }

Box3D Car(double x, double z, double ry, double w = 1.62) {
  return Box3D{1.52, w, 3.9, x, 1.65, z, ry};
}

// A detection of a true box: the labelled 2D box the priors expect (the projection divided by
// the labelled/projected ratios), depth samples around `sample_depth` with sigma 1 m, and the 3D
// box moved along the viewing ray of its centre by `depth_factor` and slightly mis-sized.
Detection Detect(const Box3D& truth, double depth_factor, double sample_depth, double score = 0.9) {
  const ObjectPriors priors = ObjectPriors::KittiTrainDefaults();
  const auto projected = ProjectedImageBox(truth, P2(), kWidth, kHeight);
  EXPECT_TRUE(projected);
  Detection d;
  d.object.type = "Car";
  const double cu = 0.5 * (projected->x1 + projected->x2), cv = 0.5 * (projected->y1 + projected->y2);
  const double hw = 0.5 * projected->Width() / priors.box_width_ratio;
  const double hh = 0.5 * projected->Height() / priors.box_height_ratio;
  d.object.box = Box2D{cu - hw, cv - hh, cu + hw, cv + hh};
  Box3D b = truth;
  const double cy = truth.y - truth.h / 2;  // the centre's y
  b.x *= depth_factor, b.z *= depth_factor;
  b.y = cy * depth_factor + truth.h / 2;
  b.ry += 0.06;
  b.l *= 1.04;
  d.object.box3d = b;
  d.object.alpha = AlphaFromRotationY(b.ry, b.x, b.z);
  d.object.score = score;
  d.depth = b.z;
  d.depth_sigma = 1.0;
  DepthSamples s;
  for (int k = 0; k < kNumDepthSamples; ++k) {
    s.depth[k] = sample_depth + 0.02 * (k - 24);
    s.sigma[k] = 1.0;
    s.selection[k] = 1.0 / kNumDepthSamples;
  }
  d.samples = s;
  return d;
}

RefineInput Frame(std::vector<Detection> detections, const std::string& id = "000001") {
  RefineInput in;
  in.id = id;
  in.P2 = P2();
  in.width = kWidth, in.height = kHeight;
  in.detections = std::move(detections);
  return in;
}

TEST(Refiner, RecoversTheTruthFromBoxesPerturbedAlongTheirRays) {
  const std::vector<Box3D> truth = {Car(-4, 12, 1.4), Car(3, 20, -1.7), Car(-2.5, 31, 0.3)};
  std::vector<Detection> detections;
  // Each box 8% too far; its depth samples say the truth, loosely (sigma 1 m).
  for (const Box3D& t : truth) detections.push_back(Detect(t, 1.08, t.z));
  const Refiner refiner{RefineOptions{}};
  RefineSummary summary;
  const std::vector<Detection> refined = refiner.RefineImage(Frame(detections), &summary);
  ASSERT_EQ(refined.size(), truth.size());
  EXPECT_EQ(summary.termination, "CONVERGENCE");
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(summary.objects[i].outcome, ObjectOutcome::kRefined);
    const Box3D& before = detections[i].object.box3d;
    const Box3D& after = refined[i].object.box3d;
    EXPECT_LT(std::abs(after.z - truth[i].z), 0.35 * std::abs(before.z - truth[i].z)) << i;
    EXPECT_GT(Overlap3D(after, truth[i]), Overlap3D(before, truth[i]) + 0.15) << i;
    EXPECT_GT(Overlap3D(after, truth[i]), 0.8) << i;
    // 2D box and score are the detection's.
    EXPECT_EQ(refined[i].object.box.x1, detections[i].object.box.x1);
    EXPECT_EQ(refined[i].object.score, detections[i].object.score);
    EXPECT_NEAR(refined[i].object.alpha, AlphaFromRotationY(after.ry, after.x, after.z), 1e-12);
  }
  EXPECT_NEAR(summary.ground.a, 1.65, 0.05);
}

TEST(Refiner, TheChangeIsBoundedAndZStaysPositive) {
  const Box3D truth = Car(1, 15, 0.2);
  // Samples at three times the depth: the box may move at most 15% of z.
  const std::vector<Detection> detections = {Detect(truth, 1.0, 45.0)};
  RefineOptions options;
  const std::vector<Detection> refined = Refiner(options).RefineImage(Frame(detections));
  const double z0 = detections[0].object.box3d.z, z1 = refined[0].object.box3d.z;
  EXPECT_LE(z1 - z0, options.max_depth_change_relative * z0 + 1e-9);
  EXPECT_GT(z1, 0);
  EXPECT_LE(std::abs(refined[0].object.box3d.ry - detections[0].object.box3d.ry),
            options.max_yaw_change + 1e-9);
}

TEST(Refiner, NonFiniteOrUnknownObjectsAreLeftAsTheyAre) {
  std::vector<Detection> detections = {Detect(Car(1, 15, 0.2), 1.05, 15), Detect(Car(-3, 25, 1), 1, 25)};
  detections[0].object.box3d.z = std::nan("");
  detections[1].object.type = "Spaceship";
  RefineSummary summary;
  const std::vector<Detection> refined = Refiner(RefineOptions{}).RefineImage(Frame(detections), &summary);
  EXPECT_TRUE(std::isnan(refined[0].object.box3d.z));
  EXPECT_EQ(refined[1].object.box3d.z, detections[1].object.box3d.z);
  EXPECT_EQ(summary.Count(ObjectOutcome::kNotRefinable), 2);
}

TEST(Refiner, WithoutConvergenceEveryObjectKeepsItsBox) {
  const std::vector<Detection> detections = {Detect(Car(-4, 12, 1.4), 1.08, 12),
                                             Detect(Car(3, 20, -1.7), 1.08, 20)};
  RefineOptions options;
  options.max_iterations = 1;
  RefineSummary summary;
  const std::vector<Detection> refined = Refiner(options).RefineImage(Frame(detections), &summary);
  EXPECT_EQ(summary.Count(ObjectOutcome::kKeptNoConvergence), 2);
  for (size_t i = 0; i < detections.size(); ++i) {
    EXPECT_EQ(refined[i].object.box3d.z, detections[i].object.box3d.z);
  }
}

TEST(Refiner, AnObjectWhoseOwnCostRoseKeepsItsBox) {
  // Two cars 1.3 m apart, 1.62 m wide each: a stiff overlap term pushes them apart, against
  // everything each detection says about itself.
  std::vector<Detection> detections = {Detect(Car(0, 20, 1.57), 1.0, 20),
                                       Detect(Car(1.2, 20.5, 1.57), 1.0, 20.5)};
  ASSERT_LT(Iou2D(detections[0].object.box, detections[1].object.box), 0.5);
  // The true boxes, so that each object starts at its own optimum.
  detections[0].object.box3d = Car(0, 20, 1.57);
  detections[1].object.box3d = Car(1.2, 20.5, 1.57);
  RefineOptions options;
  options.term(RefineTerm::kOverlap) = {true, 0.001};
  RefineSummary summary;
  const std::vector<Detection> refined = Refiner(options).RefineImage(Frame(detections), &summary);
  EXPECT_GE(summary.Count(ObjectOutcome::kKeptCostRose), 1)
      << summary.termination << " " << ObjectOutcomeName(summary.objects[0].outcome) << " "
      << summary.objects[0].initial_cost << " -> " << summary.objects[0].final_cost << " "
      << summary.objects[1].initial_cost << " -> " << summary.objects[1].final_cost;
  for (size_t i = 0; i < detections.size(); ++i) {
    if (summary.objects[i].outcome != ObjectOutcome::kKeptCostRose) continue;
    EXPECT_EQ(refined[i].object.box3d.x, detections[i].object.box3d.x);
    EXPECT_EQ(refined[i].object.box3d.z, detections[i].object.box3d.z);
    EXPECT_GT(summary.objects[i].final_cost, summary.objects[i].initial_cost);
  }
}

TEST(Refiner, SequenceModeSharesOneGroundPlaneAcrossFrames) {
  std::vector<RefineInput> frames;
  for (int f = 0; f < 6; ++f) {
    const Box3D t = Car(-3 + f, 12 + 4 * f, 0.3 * f);
    frames.push_back(Frame({Detect(t, 1.06, t.z)}, "00000" + std::to_string(f)));
  }
  RefineSummary summary;
  const auto refined = Refiner(RefineOptions{}).RefineSequence(frames, &summary);
  ASSERT_EQ(refined.size(), frames.size());
  EXPECT_EQ(summary.objects.size(), frames.size());
  EXPECT_EQ(summary.termination, "CONVERGENCE");
  EXPECT_NEAR(summary.ground.a, 1.65, 0.05);
  for (size_t f = 0; f < frames.size(); ++f) {
    const double truth = frames[f].detections[0].object.box3d.z / 1.06;
    EXPECT_LT(std::abs(refined[f][0].object.box3d.z - truth),
              0.5 * std::abs(frames[f].detections[0].object.box3d.z - truth)) << f;
  }
}

TEST(RefineOptions, AreValidated) {
  EXPECT_EQ(RefineOptions{}.Validate(), "");
  RefineOptions o;
  o.term(RefineTerm::kGround).sigma = 0;
  EXPECT_NE(o.Validate().find("ground"), std::string::npos);
  o = RefineOptions{};
  o.max_depth_change_relative = 1.5;
  EXPECT_NE(o.Validate(), "");
  o = RefineOptions{};
  o.max_iterations = 0;
  EXPECT_NE(o.Validate(), "");
  EXPECT_THROW(Refiner{o}, Error);
  EXPECT_THROW(ParseRefineTerm("gravity"), Error);
  EXPECT_EQ(ParseRefineTerm("box2d"), RefineTerm::kBox2D);
}

}  // namespace
}  // namespace monolss::geometry
