// Exactness on real KITTI data against the official devkit's numbers (kitti/SOURCE.md) and
// its own stats files.
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/eval_report.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/kitti_root.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

using Row = std::array<double, 3>;

std::string Fixed4(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4f", v);
  return buffer;
}

void ExpectRow(const Row& got, const Row& want, const std::string& what) {
  for (int d = 0; d < 3; ++d) EXPECT_EQ(Fixed4(got[d]), Fixed4(want[d])) << what << " level " << d;
}

eval::EvalResult EvaluateCar(const std::string& predictions, const std::string& split) {
  const std::string kitti = testing::SharedDir() + "/kitti";
  const KittiRoot root(kitti);
  const auto frames = eval::LoadEvalFrames(root.LabelDir(), kitti + "/predictions/" + predictions + "/data",
                                     root.ReadSplit(split));
  eval::EvalOptions options;
  options.classes = {eval::MakeEvalClass("Car")};
  return eval::Evaluate(frames, options);
}

const eval::MetricCurves& Car(const eval::EvalResult& r, eval::EvalCurve c) {
  return r.classes[0].curves[static_cast<int>(c)];
}

TEST(EvaluatorKitti, LidarCarValReproducesTheDevkitTable) {
  MONOLSS_REQUIRE_SHARED();
  const eval::EvalResult r = EvaluateCar("lidar_car_val", "val");
  EXPECT_EQ(r.num_frames, 3769);
  EXPECT_EQ(r.num_det, 123613);
  ExpectRow(Car(r, eval::EvalCurve::kImage).ap_r40, {96.6361, 91.1143, 88.1783}, "2D R40");
  ExpectRow(Car(r, eval::EvalCurve::kAos).ap_r40, {96.5802, 90.6397, 87.3838}, "AOS R40");
  ExpectRow(Car(r, eval::EvalCurve::kBev).ap_r40, {93.1014, 87.6539, 85.6051}, "BEV R40");
  ExpectRow(Car(r, eval::EvalCurve::k3D).ap_r40, {85.0879, 74.7111, 69.5075}, "3D R40");
  ExpectRow(Car(r, eval::EvalCurve::kImage).ap_r11, {90.7186, 89.4479, 87.7574}, "2D R11");
  ExpectRow(Car(r, eval::EvalCurve::kBev).ap_r11, {89.7469, 87.5108, 82.6696}, "BEV R11");
  ExpectRow(Car(r, eval::EvalCurve::k3D).ap_r11, {84.2629, 75.3337, 67.9719}, "3D R11");
}

TEST(EvaluatorKitti, MonodleValDevReproducesTheDevkitTable) {
  MONOLSS_REQUIRE_SHARED();
  // These 2-decimal predictions hold degenerate box pairs (shared, collinear edges).
  const eval::EvalResult r = EvaluateCar("monodle_val_dev", "val_dev");
  EXPECT_EQ(r.num_frames, 1885);
  ExpectRow(Car(r, eval::EvalCurve::kImage).ap_r40, {95.9912, 91.9446, 84.8570}, "2D R40");
  ExpectRow(Car(r, eval::EvalCurve::kAos).ap_r40, {94.7313, 90.4834, 82.4906}, "AOS R40");
  ExpectRow(Car(r, eval::EvalCurve::kBev).ap_r40, {27.0655, 21.3473, 18.7152}, "BEV R40");
  ExpectRow(Car(r, eval::EvalCurve::k3D).ap_r40, {19.1093, 14.8489, 13.3772}, "3D R40");
  ExpectRow(Car(r, eval::EvalCurve::kImage).ap_r11, {90.1363, 88.3979, 79.9332}, "2D R11");
  ExpectRow(Car(r, eval::EvalCurve::kAos).ap_r11, {88.9954, 87.0785, 77.9595}, "AOS R11");
  ExpectRow(Car(r, eval::EvalCurve::kBev).ap_r11, {32.1547, 25.0204, 24.0781}, "BEV R11");
  ExpectRow(Car(r, eval::EvalCurve::k3D).ap_r11, {24.4527, 21.0010, 18.1767}, "3D R11");
}

TEST(EvaluatorKitti, LidarCarN7480ReproducesTheDevkitStatsFilesByteForByte) {
  MONOLSS_REQUIRE_SHARED();
  const std::string kitti = testing::SharedDir() + "/kitti";
  std::vector<std::string> ids;
  for (int i = 0; i < 7480; ++i) {
    char id[8];
    std::snprintf(id, sizeof(id), "%06d", i);
    ids.push_back(id);
  }
  eval::EvalInputOptions input;
  input.missing_as_empty = true;  // the devkit was given empty files for the train ids
  eval::EvalInputStats stats;
  const auto frames = eval::LoadEvalFrames(kitti + "/training/label_2",
                                     kitti + "/predictions/lidar_car_val/data", ids, input, &stats);
  EXPECT_EQ(stats.missing_result_files, 7480 - 3769 + 1);  // 007480 is in val but not here
  const eval::EvalResult r = eval::Evaluate(frames);
  testing::ScratchDir out;
  eval::WriteDevkitStats(r, out.path());
  const std::string reference = kitti + "/predictions/lidar_car_val/official_cpp_stats_N7480/";
  int compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(reference)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(testing::ReadFile(out.path() + "/" + name), testing::ReadFile(entry.path().string()))
        << name;
    ++compared;
  }
  EXPECT_EQ(compared, 4);
  // Only Car has detections, so only Car's files exist, as with the devkit.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(out.path()),
                          std::filesystem::directory_iterator()),
            4);
}

TEST(EvaluatorKitti, GroundTruthAgainstItselfIsOneHundredInEveryCell) {
  MONOLSS_REQUIRE_SHARED();
  const KittiRoot root(testing::SharedDir() + "/kitti");
  auto frames = eval::LoadEvalFrames(root.LabelDir(), root.LabelDir(), root.ReadSplit("val"));
  eval::EvalOptions options;
  options.classes = {eval::MakeEvalClass("Car")};
  // DontCare lines read as detections carry alpha = -10, which (as in the devkit) turns AOS off.
  EXPECT_FALSE(eval::Evaluate(frames, options).aos_computed);
  for (eval::EvalFrame& frame : frames) {
    std::vector<KittiObject> objects;
    for (const KittiObject& o : frame.det)
      if (o.type != "DontCare") objects.push_back(o);
    frame.det = objects;
  }
  options.classes = {eval::MakeEvalClass("Car"), eval::MakeEvalClass("Pedestrian"), eval::MakeEvalClass("Cyclist"),
                     eval::MakeEvalClass("Van"), eval::MakeEvalClass("Truck")};
  const eval::EvalResult r = eval::Evaluate(frames, options);
  EXPECT_TRUE(r.aos_computed);
  for (const eval::ClassEvaluation& ce : r.classes) {
    for (int c = 0; c < eval::kNumCurves; ++c) {
      ASSERT_TRUE(ce.curves[c].evaluated) << ce.spec.name;
      for (int d = 0; d < eval::kNumDifficulties; ++d) {
        EXPECT_DOUBLE_EQ(ce.curves[c].ap_r40[d], 100) << ce.spec.name << " curve " << c << " " << d;
        EXPECT_DOUBLE_EQ(ce.curves[c].ap_r11[d], 100) << ce.spec.name << " curve " << c << " " << d;
      }
    }
  }
}

}  // namespace
}  // namespace monolss
