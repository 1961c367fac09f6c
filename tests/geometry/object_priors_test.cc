#include "monolss/geometry/object_priors.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "monolss/core/split.h"
#include "tests/core/test_support.h"

namespace monolss::geometry {
namespace {

// Prints the measured priors in the form of geometry/kitti_train_priors.inc.
void PrintAsInclude(const ObjectPriors& p) {
  for (const auto& [type, d] : p.dimensions) {
    std::printf("dims(\"%s\", %.6f, %.6f, %.6f, %.6f, %.6f, %.6f, %d);\n", type.c_str(),
                d.mean_log[0], d.mean_log[1], d.mean_log[2], d.std_log[0], d.std_log[1],
                d.std_log[2], d.count);
  }
  std::printf("p.box_height_ratio = %.6f;\np.box_width_ratio = %.6f;\n", p.box_height_ratio,
              p.box_width_ratio);
  std::printf("p.ground_mean = {%.6f, %.6f, %.6f};\n", p.ground_mean.a, p.ground_mean.b,
              p.ground_mean.c);
  std::printf("p.ground_std = {%.6f, %.6f, %.6f};\n", p.ground_std.a, p.ground_std.b,
              p.ground_std.c);
  std::printf("p.ground_residual = %.6f;\n", p.ground_residual);
}

TEST(ObjectPriorsTest, DefaultsAreWhatKittiTrainGives) {
  MONOLSS_REQUIRE_SHARED();
  const std::string root = testing::SharedDir() + "/kitti";
  const ObjectPriors measured =
      MeasureObjectPriors(root, ReadSplitFile(root + "/ImageSets/train.txt"));
  const ObjectPriors defaults = ObjectPriors::KittiTrainDefaults();
  bool same = measured.dimensions.size() == defaults.dimensions.size();
  for (const auto& [type, d] : measured.dimensions) {
    const DimensionPrior* e = defaults.Dimensions(type);
    same = same && e && e->count == d.count;
    for (int j = 0; same && j < 3; ++j) {
      same = std::abs(e->mean_log[j] - d.mean_log[j]) < 1e-6 &&
             std::abs(e->std_log[j] - d.std_log[j]) < 1e-6;
    }
  }
  same = same && std::abs(measured.box_height_ratio - defaults.box_height_ratio) < 1e-6 &&
         std::abs(measured.box_width_ratio - defaults.box_width_ratio) < 1e-6 &&
         std::abs(measured.ground_mean.a - defaults.ground_mean.a) < 1e-6 &&
         std::abs(measured.ground_mean.c - defaults.ground_mean.c) < 1e-6 &&
         std::abs(measured.ground_std.a - defaults.ground_std.a) < 1e-6 &&
         std::abs(measured.ground_residual - defaults.ground_residual) < 1e-6;
  if (!same) PrintAsInclude(measured);
  EXPECT_TRUE(same) << "the compiled-in priors differ from KITTI train (printed above)";
  // Sanity of what was measured: a KITTI car is ~1.5 x 1.6 x 3.9 m, the camera 1.65 m high.
  const DimensionPrior* car = measured.Dimensions("Car");
  ASSERT_NE(car, nullptr);
  EXPECT_NEAR(std::exp(car->mean_log[0]), 1.53, 0.05);
  EXPECT_NEAR(std::exp(car->mean_log[2]), 3.88, 0.1);
  EXPECT_NEAR(measured.ground_mean.a, 1.65, 0.1);
  EXPECT_GT(measured.box_height_ratio, 0.9);
  EXPECT_LT(measured.box_height_ratio, 1.2);
}

TEST(ObjectPriorsTest, UnknownClassHasNoDimensions) {
  EXPECT_EQ(ObjectPriors::KittiTrainDefaults().Dimensions("Spaceship"), nullptr);
}

}  // namespace
}  // namespace monolss::geometry
