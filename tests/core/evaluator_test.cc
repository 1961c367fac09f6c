// The devkit's rules on small hand-made frames, each test isolating one rule.
#include "monolss/core/eval/evaluation.h"

#include <gtest/gtest.h>

#include "monolss/core/error.h"

namespace monolss {
namespace {

KittiObject Gt(const std::string& type, Box2D box, double z = 20, int occluded = 0,
               double truncated = 0) {
  KittiObject o;
  o.type = type;
  o.box = box;
  o.occluded = occluded;
  o.truncated = truncated;
  o.alpha = 0.3;
  o.box3d = Box3D{1.5, 1.6, 3.9, (box.x1 + box.x2) / 100.0, 1.6, z, 0.2};
  return o;
}

KittiObject Det(const KittiObject& gt, double score, std::string type = "") {
  KittiObject d = gt;
  if (!type.empty()) d.type = type;
  d.score = score;
  d.truncated = -1;
  d.occluded = -1;
  return d;
}

eval::EvalOptions CarOnly() {
  eval::EvalOptions options;
  options.classes = {eval::MakeEvalClass("Car")};
  options.num_threads = 2;
  return options;
}

const eval::MetricCurves& Curve(const eval::EvalResult& r, eval::EvalCurve c, int class_index = 0) {
  return r.classes[class_index].curves[static_cast<int>(c)];
}

// 50 frames, each with one easy car detected perfectly.
std::vector<eval::EvalFrame> PerfectFrames(int n = 50) {
  std::vector<eval::EvalFrame> frames(n);
  for (int f = 0; f < n; ++f) {
    frames[f].id = std::to_string(f);
    frames[f].gt = {Gt("Car", {100, 100, 200, 180})};
    frames[f].det = {Det(frames[f].gt[0], 0.9)};
  }
  return frames;
}

TEST(Evaluator, PerfectDetectionsGiveOneHundredEverywhere) {
  const eval::EvalResult r = eval::Evaluate(PerfectFrames(), CarOnly());
  for (int c = 0; c < eval::kNumCurves; ++c) {
    const eval::MetricCurves& curve = r.classes[0].curves[c];
    ASSERT_TRUE(curve.evaluated) << c;
    for (int d = 0; d < eval::kNumDifficulties; ++d) {
      EXPECT_DOUBLE_EQ(curve.ap_r40[d], 100) << c << " " << d;
      EXPECT_DOUBLE_EQ(curve.ap_r11[d], 100) << c << " " << d;
    }
  }
  EXPECT_EQ(r.classes[0].num_gt[0], 50);
}

TEST(Evaluator, FewerThanFortyGroundTruthsKeepTheDevkitGlitch) {
  // With 39 valid GT every TP pushes a threshold: 39 points of precision 1, R40 = 38/40.
  const eval::EvalResult r = eval::Evaluate(PerfectFrames(39), CarOnly());
  EXPECT_NEAR(Curve(r, eval::EvalCurve::kImage).ap_r40[0], 95.0, 1e-9);
}

TEST(Evaluator, OverlapMustStrictlyExceedTheMinimum) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  for (eval::EvalFrame& f : frames) f.det[0].box = Box2D{100, 100, 170, 180};  // IoU exactly 0.7
  EXPECT_EQ(Curve(eval::Evaluate(frames, CarOnly()), eval::EvalCurve::kImage).ap_r40[0], 0.0);
  for (eval::EvalFrame& f : frames) f.det[0].box = Box2D{100, 100, 170.5, 180};
  EXPECT_DOUBLE_EQ(Curve(eval::Evaluate(frames, CarOnly()), eval::EvalCurve::kImage).ap_r40[0], 100.0);
}

TEST(Evaluator, FalsePositivesLowerPrecision) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  // A confident false positive in every frame: precision 0.5 at every recall.
  for (eval::EvalFrame& f : frames) f.det.push_back(Det(Gt("Car", {500, 100, 600, 180}, 40), 0.95));
  const eval::EvalResult r = eval::Evaluate(frames, CarOnly());
  EXPECT_NEAR(Curve(r, eval::EvalCurve::kImage).ap_r40[0], 50.0, 1e-9);
  // A low-scoring one does not hurt: precision is taken at the TP thresholds.
  for (eval::EvalFrame& f : frames) f.det.back().score = 0.1;
  EXPECT_NEAR(Curve(eval::Evaluate(frames, CarOnly()), eval::EvalCurve::kImage).ap_r40[0], 100.0, 1e-9);
}

TEST(Evaluator, DontCareAbsorbsDetectionsIn2DOnly) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  for (eval::EvalFrame& f : frames) {
    KittiObject dc = Gt("DontCare", {480, 90, 620, 200});
    dc.box3d = Box3D{-1, -1, -1, -1000, -1000, -1000, -10};
    f.gt.push_back(dc);
    f.det.push_back(Det(Gt("Car", {500, 100, 600, 180}, 40), 0.95));  // inside the DontCare
  }
  const eval::EvalResult r = eval::Evaluate(frames, CarOnly());
  EXPECT_NEAR(Curve(r, eval::EvalCurve::kImage).ap_r40[0], 100.0, 1e-9);
  EXPECT_NEAR(Curve(r, eval::EvalCurve::kBev).ap_r40[0], 50.0, 1e-9);  // a plain FP in BEV
}

TEST(Evaluator, NeighbourClassesAreNeitherMissesNorFalsePositives) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  for (eval::EvalFrame& f : frames) {
    f.gt.push_back(Gt("Van", {500, 100, 600, 180}, 40));  // undetected Van: no FN for Car
    f.gt.push_back(Gt("Van", {800, 100, 900, 180}, 40));
    f.det.push_back(Det(f.gt.back(), 0.95, "Car"));  // a Car detection on a Van: no FP
    f.det.push_back(Det(Gt("Truck", {300, 200, 400, 300}, 30), 0.95, "Van"));  // other class
  }
  const eval::EvalResult r = eval::Evaluate(frames, CarOnly());
  EXPECT_NEAR(Curve(r, eval::EvalCurve::kImage).ap_r40[0], 100.0, 1e-9);
  EXPECT_EQ(r.classes[0].num_gt[0], 50);
}

TEST(Evaluator, DifficultyFiltersAreCumulative) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  for (eval::EvalFrame& f : frames) {
    f.gt.push_back(Gt("Car", {300, 100, 400, 135}, 40, 1));  // 35 px, partly occluded: moderate
    f.gt.push_back(Gt("Car", {500, 100, 600, 200}, 40, 2, 0.4));  // hard
    f.gt.push_back(Gt("Car", {700, 100, 800, 140}, 40));  // exactly 40 px: not easy (<=)
  }
  const eval::EvalResult r = eval::Evaluate(frames, CarOnly());
  EXPECT_EQ(r.classes[0].num_gt[0], 50);
  EXPECT_EQ(r.classes[0].num_gt[1], 150);
  EXPECT_EQ(r.classes[0].num_gt[2], 200);
  // Only the first car is detected: recall 1/3 moderate, 1/4 hard.
  EXPECT_NEAR(Curve(r, eval::EvalCurve::kImage).ap_r40[0], 100.0, 1e-9);
  EXPECT_LT(Curve(r, eval::EvalCurve::kImage).ap_r40[1], 40.0);
  EXPECT_LT(Curve(r, eval::EvalCurve::kImage).ap_r40[2], Curve(r, eval::EvalCurve::kImage).ap_r40[1]);
}

TEST(Evaluator, SmallDetectionsAreIgnoredNotFalsePositives) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  for (eval::EvalFrame& f : frames) f.det.push_back(Det(Gt("Car", {500, 100, 530, 120}, 60), 0.99));
  EXPECT_NEAR(Curve(eval::Evaluate(frames, CarOnly()), eval::EvalCurve::kImage).ap_r40[0], 100.0, 1e-9);
}

TEST(Evaluator, AosMeasuresOrientationAndMinusTenDisablesIt) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  for (eval::EvalFrame& f : frames) f.det[0].alpha = f.gt[0].alpha + M_PI / 2;  // similarity 0.5
  eval::EvalResult r = eval::Evaluate(frames, CarOnly());
  EXPECT_TRUE(r.aos_computed);
  EXPECT_NEAR(Curve(r, eval::EvalCurve::kAos).ap_r40[0], 50.0, 1e-4);
  frames[7].det[0].alpha = -10;
  r = eval::Evaluate(frames, CarOnly());
  EXPECT_FALSE(r.aos_computed);
  EXPECT_FALSE(Curve(r, eval::EvalCurve::kAos).evaluated);
  EXPECT_TRUE(Curve(r, eval::EvalCurve::kImage).evaluated);
}

TEST(Evaluator, MetricsAreEvaluatedOnlyWhenDetectionsProvideThem) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  for (eval::EvalFrame& f : frames) {
    f.det[0].box3d.h = -1;  // BEV-only results: no 3D
    f.det[0].box3d.y = -1000;
  }
  eval::EvalResult r = eval::Evaluate(frames, CarOnly());
  EXPECT_TRUE(Curve(r, eval::EvalCurve::kBev).evaluated);
  EXPECT_FALSE(Curve(r, eval::EvalCurve::k3D).evaluated);
  for (eval::EvalFrame& f : frames) f.det[0].box.x1 = -1;  // no 2D box
  r = eval::Evaluate(frames, CarOnly());
  EXPECT_FALSE(Curve(r, eval::EvalCurve::kImage).evaluated);
  EXPECT_TRUE(Curve(r, eval::EvalCurve::kBev).evaluated);
  EXPECT_EQ(r.classes[0].num_gt[0], 50);  // still reported from the BEV task
}

TEST(Evaluator, ClassNamesMatchCaseInsensitively) {
  std::vector<eval::EvalFrame> frames = PerfectFrames();
  for (eval::EvalFrame& f : frames) f.det[0].type = "car";
  EXPECT_NEAR(Curve(eval::Evaluate(frames, CarOnly()), eval::EvalCurve::kImage).ap_r40[0], 100.0, 1e-9);
}

TEST(Evaluator, ResultsDoNotDependOnThreadCount) {
  std::vector<eval::EvalFrame> frames = PerfectFrames(200);
  for (size_t f = 0; f < frames.size(); ++f) {
    frames[f].det[0].score = 0.001 * f;
    frames[f].det[0].box.x2 += f % 37;
    frames[f].det[0].box3d.z += 0.01 * (f % 41);
  }
  eval::EvalOptions one = CarOnly(), many = CarOnly();
  one.num_threads = 1;
  many.num_threads = 4;
  const eval::EvalResult a = eval::Evaluate(frames, one), b = eval::Evaluate(frames, many);
  for (int c = 0; c < eval::kNumCurves; ++c) {
    EXPECT_EQ(a.classes[0].curves[c].precision, b.classes[0].curves[c].precision);
  }
}

TEST(Evaluator, OptionsAreValidated) {
  eval::EvalOptions options;
  options.classes = {};
  EXPECT_FALSE(options.Validate().empty());
  options.classes = {eval::MakeEvalClass("Car"), eval::MakeEvalClass("car")};
  EXPECT_NE(options.Validate().find("twice"), std::string::npos);
  options.classes = {{"Car", {0.7, 1.5, 0.7}}};
  EXPECT_NE(options.Validate().find("[0, 1)"), std::string::npos);
  EXPECT_THROW(eval::Evaluate({}, options), Error);
  EXPECT_THROW(eval::MakeEvalClass("Tram"), Error);
  const eval::EvalClass loose = eval::MakeEvalClass("pedestrian", eval::OverlapSet::kLoose);
  EXPECT_EQ(loose.name, "Pedestrian");
  EXPECT_EQ(loose.min_overlap, (std::array<double, 3>{0.5, 0.25, 0.25}));
}

TEST(Evaluator, AveragePrecisionUsesTheDevkitsPoints) {
  std::array<double, eval::kNumRecallPoints> curve{};
  curve[0] = 1;  // counted by R11 only
  curve[40] = 1;
  EXPECT_NEAR(eval::AveragePrecisionR40(curve), 100.0 / 40, 1e-12);
  EXPECT_NEAR(eval::AveragePrecisionR11(curve), 200.0 / 11, 1e-12);
  EXPECT_EQ(eval::AsWrittenByDevkit(0.12345649), 0.123456);
}

}  // namespace
}  // namespace monolss
