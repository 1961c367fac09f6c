#include "monolss/core/box3d.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "monolss/core/calibration.h"
#include "monolss/core/iou.h"
#include "monolss/core/kitti_label.h"
#include "monolss/core/kitti_root.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

ProjectionMatrix KittiP2() {
  ProjectionMatrix p;
  p << 721.5377, 0, 609.5593, 44.85728, 0, 721.5377, 172.854, 0.2163791, 0, 0, 1, 0.002745884;
  return p;
}

TEST(Box3D, CornersFollowKittiConventions) {
  const Box3D box{1.5, 1.6, 4.0, 2.0, 1.7, 20.0, 0.0};
  const Eigen::Matrix<double, 3, 8> c = BoxCorners(box);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(c(1, i), 1.7);       // bottom face at y
  for (int i = 4; i < 8; ++i) EXPECT_DOUBLE_EQ(c(1, i), 1.7 - 1.5);  // y points down
  EXPECT_TRUE(c.col(0).isApprox(Eigen::Vector3d(4.0, 1.7, 20.8)));  // (+l/2, +w/2) at ry = 0
  const Eigen::Vector3d centre = c.rowwise().mean();
  EXPECT_TRUE(centre.isApprox(Eigen::Vector3d(2.0, 1.7 - 0.75, 20.0)));
  // ry = pi/2: the length runs along -z.
  const Eigen::Matrix<double, 3, 8> r = BoxCorners({1.5, 1.6, 4.0, 0, 0, 20.0, M_PI / 2});
  EXPECT_NEAR(r(2, 0), 18.0, 1e-12);
  EXPECT_NEAR(r(0, 0), 0.8, 1e-12);
}

TEST(Box3D, ProjectedBoxIsTheExtentOfTheCorners) {
  const ProjectionMatrix P = KittiP2();
  const Box3D box{1.5, 1.6, 4.0, 2.0, 1.7, 20.0, 0.3};
  const std::optional<Box2D> b = ProjectedImageBox(box, P, 1242, 375);
  ASSERT_TRUE(b.has_value());
  const Eigen::Matrix<double, 3, 8> c = BoxCorners(box);
  double x1 = 1e9, x2 = -1e9, y1 = 1e9, y2 = -1e9;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector2d uv = *ProjectPoint(P, c.col(i));
    x1 = std::min(x1, uv.x()), x2 = std::max(x2, uv.x());
    y1 = std::min(y1, uv.y()), y2 = std::max(y2, uv.y());
  }
  EXPECT_NEAR(b->x1, x1, 1e-9);
  EXPECT_NEAR(b->x2, x2, 1e-9);
  EXPECT_NEAR(b->y1, y1, 1e-9);
  EXPECT_NEAR(b->y2, y2, 1e-9);
}

TEST(Box3D, ProjectedBoxIsClippedToTheImageAndHandlesTheCameraPlane) {
  const ProjectionMatrix P = KittiP2();
  // Far to the left: clipped at x = 0.
  const auto left = ProjectedImageBox({1.5, 1.6, 4.0, -8.0, 1.7, 10.0, 0.0}, P, 1242, 375);
  ASSERT_TRUE(left.has_value());
  EXPECT_EQ(left->x1, 0.0);
  // Straddling the camera plane (a car passing beside us): still a valid, clipped box.
  const auto beside = ProjectedImageBox({1.5, 1.8, 6.0, -3.0, 1.7, 1.0, M_PI / 2}, P, 1242, 375);
  ASSERT_TRUE(beside.has_value());
  EXPECT_EQ(beside->x1, 0.0);
  EXPECT_EQ(beside->y2, 374.0);
  EXPECT_GT(beside->x2, 0.0);
  // Entirely behind the camera, or outside the image: nothing.
  EXPECT_FALSE(ProjectedImageBox({1.5, 1.6, 4.0, 0, 1.7, -10.0, 0}, P, 1242, 375).has_value());
  EXPECT_FALSE(ProjectedImageBox({1.5, 1.6, 4.0, 80, 1.7, 10.0, 0}, P, 1242, 375).has_value());
}

TEST(Box3D, AlphaAndRotationYAreInverse) {
  for (double ry = -3.1; ry < 3.1; ry += 0.37) {
    for (double x = -20; x <= 20; x += 7) {
      const double alpha = AlphaFromRotationY(ry, x, 15.0);
      EXPECT_GE(alpha, -M_PI);
      EXPECT_LT(alpha, M_PI);
      EXPECT_NEAR(WrapAngle(RotationYFromAlpha(alpha, x, 15.0) - ry), 0, 1e-12);
    }
  }
  EXPECT_NEAR(AlphaFromRotationY(0, 10, 10), -M_PI / 4, 1e-12);  // to the right: alpha < ry
  EXPECT_NEAR(WrapAngle(3 * M_PI), -M_PI, 1e-12);
}

TEST(Box3D, RealLabelsAgreeWithTheGeometry) {
  MONOLSS_REQUIRE_SHARED();
  const KittiRoot root(testing::SharedDir() + "/kitti");
  int objects = 0, alpha_ok = 0, fully_visible = 0, box_ok = 0;
  for (const std::string& id : root.ReadSplit("val_dev")) {
    const Calibration calib = ReadCalibrationFile(root.CalibPath(id));
    for (const KittiObject& o : ReadLabelFile(root.LabelPath(id))) {
      if (o.type != "Car") continue;
      ++objects;
      const double alpha = AlphaFromRotationY(o.box3d.ry, o.box3d.x, o.box3d.z);
      // KITTI's alphas were not computed from the rounded labels: most agree to 0.01, a few
      // objects differ by up to ~0.1.
      alpha_ok += std::fabs(WrapAngle(alpha - o.alpha)) < 0.05;
      if (o.truncated == 0 && o.occluded == 0) {
        ++fully_visible;
        const auto projected = ProjectedImageBox(o.box3d, calib.P2(), 1242, 375);
        box_ok += projected && Iou2D(*projected, o.box) > 0.7;
      }
    }
  }
  ASSERT_GT(objects, 5000);
  EXPECT_GT(alpha_ok, 0.98 * objects);
  EXPECT_GT(box_ok, 0.97 * fully_visible);
}

}  // namespace
}  // namespace monolss
