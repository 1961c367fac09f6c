// Every cost functor's derivatives against central finite differences, and the residuals'
// values at known points.
#include "monolss/geometry/internal/refine_costs.h"

#include <random>

#include <gtest/gtest.h>

#include "monolss/core/box3d.h"
#include "monolss/core/error.h"
#include "monolss/core/synth/kitti_cameras.h"

namespace monolss::geometry {
namespace {

const ProjectionMatrix& KittiP2() { return synth::KittiCameras().front().calib.P2(); }

// Compares the Jacobians of `cost` at `parameters` with central differences of its residuals.
void ExpectJacobiansMatchFiniteDifferences(const ceres::CostFunction& cost,
                                           std::vector<std::vector<double>> parameters,
                                           double tolerance = 1e-5) {
  const int num_residuals = cost.num_residuals();
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  ASSERT_EQ(sizes.size(), parameters.size());
  std::vector<double*> blocks;
  for (auto& p : parameters) blocks.push_back(p.data());
  std::vector<std::vector<double>> jacobians(sizes.size());
  std::vector<double*> jacobian_ptrs;
  for (size_t b = 0; b < sizes.size(); ++b) {
    jacobians[b].resize(num_residuals * sizes[b]);
    jacobian_ptrs.push_back(jacobians[b].data());
  }
  std::vector<double> residuals(num_residuals);
  ASSERT_TRUE(cost.Evaluate(blocks.data(), residuals.data(), jacobian_ptrs.data()));
  const double h = 1e-6;
  for (size_t b = 0; b < sizes.size(); ++b) {
    for (int j = 0; j < sizes[b]; ++j) {
      std::vector<double> plus(num_residuals), minus(num_residuals);
      const double saved = parameters[b][j];
      parameters[b][j] = saved + h;
      ASSERT_TRUE(cost.Evaluate(blocks.data(), plus.data(), nullptr));
      parameters[b][j] = saved - h;
      ASSERT_TRUE(cost.Evaluate(blocks.data(), minus.data(), nullptr));
      parameters[b][j] = saved;
      for (int r = 0; r < num_residuals; ++r) {
        const double numeric = (plus[r] - minus[r]) / (2 * h);
        const double analytic = jacobians[b][r * sizes[b] + j];
        EXPECT_NEAR(analytic, numeric, tolerance * std::max(1.0, std::abs(numeric)))
            << "block " << b << " parameter " << j << " residual " << r;
      }
    }
  }
}

TEST(RefineCosts, CornersFromParametersAreCoreBoxCorners) {
  const Box3D box{1.52, 1.63, 3.88, -2.4, 1.71, 17.3, 0.7};
  const double object[7] = {box.x, box.y, box.z, box.ry,
                            std::log(box.h), std::log(box.w), std::log(box.l)};
  double corners[8][3];
  BoxCornersFromParameters(object, corners);
  const auto expected = BoxCorners(box);
  for (int k = 0; k < 8; ++k) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(corners[k][j], expected(j, k), 1e-12);
  }
}

TEST(RefineCosts, Box2DIsZeroOnTheProjectedBoxAndDerivativesAreRight) {
  const Box3D box{1.52, 1.63, 3.88, -2.4, 1.71, 17.3, 0.7};
  const auto projected = ProjectedImageBox(box, KittiP2(), 100000, 100000);
  ASSERT_TRUE(projected);
  auto* functor = new Box2DResidual{KittiP2(),
                                    {projected->x1, projected->y1, projected->x2, projected->y2},
                                    {3, 3, 3, 0}};  // bottom side unused
  ceres::AutoDiffCostFunction<Box2DResidual, 4, 7> cost(functor);
  std::vector<std::vector<double>> p = {
      {box.x, box.y, box.z, box.ry, std::log(box.h), std::log(box.w), std::log(box.l)}};
  std::vector<double*> blocks = {p[0].data()};
  double r[4];
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0, 1e-9);
  p[0][2] += 1.5;  // farther: the box shrinks, its left side moves right
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r, nullptr));
  EXPECT_GT(r[0], 0.5);
  EXPECT_EQ(r[3], 0);
  ExpectJacobiansMatchFiniteDifferences(cost, p);
}

TEST(RefineCosts, CentreGroundDimsYawAndOverlapDerivatives) {
  ExpectJacobiansMatchFiniteDifferences(
      ceres::AutoDiffCostFunction<CentreResidual, 2, 7>(
          new CentreResidual{KittiP2(), 640, 190, 1.5}),
      {{-2.4, 1.71, 17.3, 0.5, 0.41, 0.49, 1.35}});
  ExpectJacobiansMatchFiniteDifferences(
      ceres::AutoDiffCostFunction<GroundContactResidual, 1, 7, 3>(new GroundContactResidual{0.1}),
      {{-2.4, 1.71, 17.3, 0.5, 0.41, 0.49, 1.35}, {1.64, -0.02, 0.002}});
  auto* dims = new DimensionResidual{{0.4, 0.5, 1.3}, 0.05, {0.42, 0.48, 1.35}, {0.085, 0.067, 0.116}};
  ExpectJacobiansMatchFiniteDifferences(
      ceres::AutoDiffCostFunction<DimensionResidual, 6, 7>(dims),
      {{-2.4, 1.71, 17.3, 0.5, 0.45, 0.47, 1.31}});
  ExpectJacobiansMatchFiniteDifferences(
      ceres::AutoDiffCostFunction<YawResidual, 1, 7>(new YawResidual{0.3, 0.1}),
      {{-2.4, 1.71, 17.3, 0.45, 0.41, 0.49, 1.35}});
  // Overlapping pair (centres 1.2 m apart, widths 1.6 m): an active residual.
  ceres::AutoDiffCostFunction<OverlapResidual, 1, 7, 7> overlap(new OverlapResidual{0.1});
  ExpectJacobiansMatchFiniteDifferences(overlap, {{0, 1.7, 20, 0.1, 0.4, std::log(1.6), 1.3},
                                                  {1.0, 1.7, 20.6, 0.2, 0.4, std::log(1.6), 1.3}});
  double r = 0;
  std::vector<std::vector<double>> apart = {{0, 1.7, 20, 0.1, 0.4, std::log(1.6), 1.3},
                                            {3.0, 1.7, 20, 0.2, 0.4, std::log(1.6), 1.3}};
  std::vector<double*> blocks = {apart[0].data(), apart[1].data()};
  ASSERT_TRUE(overlap.Evaluate(blocks.data(), &r, nullptr));
  EXPECT_EQ(r, 0);
}

TEST(RefineCosts, DepthMixtureIsTheNegativeLogLikelihoodWithTheRightDerivative) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.5);
  std::vector<DepthMixtureCost::Component> components;
  for (int k = 0; k < 49; ++k) {
    components.push_back({20 + noise(rng), 0.5 + 0.02 * k, k == 24 ? 0.5 : 0.5 / 48});
  }
  const DepthMixtureCost cost(components);
  // r^2 / 2 = nll - min nll, and the residual is 0 at the mode.
  for (double z : {15.0, 19.0, 20.3, 26.0}) {
    std::vector<double> location = {0, 1.7, z, 0.3, 0.4, 0.5, 1.3};
    const double* blocks[1] = {location.data()};
    double r = 0;
    ASSERT_TRUE(cost.Evaluate(blocks, &r, nullptr));
    EXPECT_NEAR(0.5 * r * r, cost.NegLogLikelihood(z) - cost.min_nll(), 1e-9);
    EXPECT_EQ(r > 0, z > cost.mode());
    ExpectJacobiansMatchFiniteDifferences(cost, {location}, 1e-4);
  }
  double d1 = 0;
  cost.NegLogLikelihood(cost.mode(), &d1);
  EXPECT_NEAR(d1, 0, 1e-6);
}

TEST(RefineCosts, DepthMixtureRejectsBadComponents) {
  EXPECT_THROW(DepthMixtureCost({{20, 0, 1}}), Error);
  EXPECT_THROW(DepthMixtureCost({{std::nan(""), 1, 1}}), Error);
  EXPECT_THROW(DepthMixtureCost({{20, 1, 0}}), Error);
}

}  // namespace
}  // namespace monolss::geometry
