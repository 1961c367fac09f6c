#include "monolss/core/iou.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace monolss {
namespace {

Box3D Bev(double x, double z, double l, double w, double ry, double y = 1.6, double h = 1.5) {
  return Box3D{h, w, l, x, y, z, ry};
}

// Is (px, pz) inside the footprint of box?
bool Inside(const Box3D& b, double px, double pz) {
  const double c = std::cos(b.ry), s = std::sin(b.ry);
  const double dx = px - b.x, dz = pz - b.z;
  // Inverse of x' = c dl + s dw, z' = -s dl + c dw.
  const double dl = c * dx - s * dz, dw = s * dx + c * dz;
  return std::fabs(dl) <= b.l / 2 && std::fabs(dw) <= b.w / 2;
}

TEST(Iou2D, DevkitFormula) {
  EXPECT_DOUBLE_EQ(Iou2D({0, 0, 10, 10}, {5, 0, 15, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(Iou2D({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_EQ(Iou2D({0, 0, 10, 10}, {10, 0, 20, 10}), 0.0);  // touching
  EXPECT_EQ(Iou2D({0, 0, 10, 10}, {20, 20, 30, 30}), 0.0);
  EXPECT_DOUBLE_EQ(Overlap2D({0, 0, 10, 10}, {5, 0, 100, 100}, OverlapNormalizer::kFirst), 0.5);
  EXPECT_DOUBLE_EQ(Iou2D({0, 0, 10, 10}, {0, 0, 7, 10}), 0.7);
}

TEST(IouBev, IdenticalBoxesGiveExactlyOne) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 1000; ++k) {
    const Box3D b = Bev(20 * u(rng), 30 + 20 * u(rng), 4 + u(rng), 1.7 + 0.2 * u(rng), 3.2 * u(rng));
    EXPECT_EQ(IouBev(b, b), 1.0);
    // 3D divides by h * l * w like the devkit, not by the polygon area: 1 up to rounding.
    EXPECT_NEAR(Iou3D(b, b), 1.0, 1e-12);
  }
}

TEST(IouBev, SharedAndCollinearEdges) {
  // Side by side, sharing an edge: no overlap.
  EXPECT_EQ(IouBev(Bev(0, 10, 4, 2, 0), Bev(4, 10, 4, 2, 0)), 0.0);
  // Shifted by half a length along collinear edges: 1/3.
  EXPECT_NEAR(IouBev(Bev(0, 10, 4, 2, 0), Bev(2, 10, 4, 2, 0)), 1.0 / 3, 1e-14);
  // Rounded labels: same width, ry and z, collinear long edges (the Python float32 trap).
  // The 0.5 m shift in z splits into along-length and across-width parts in the box frame.
  const double along = 0.5 * std::fabs(std::sin(-1.57)), across = 0.5 * std::fabs(std::cos(-1.57));
  const double inter = (3.88 - along) * (1.63 - across);
  EXPECT_NEAR(IouBev(Bev(1.23, 20.45, 3.88, 1.63, -1.57), Bev(1.23, 20.95, 3.88, 1.63, -1.57)),
              inter / (2 * 3.88 * 1.63 - inter), 1e-12);
  // Touching corners only.
  EXPECT_EQ(IouBev(Bev(0, 10, 2, 2, 0), Bev(2, 12, 2, 2, 0)), 0.0);
}

TEST(IouBev, ContainmentGivesTheAreaRatio) {
  EXPECT_NEAR(IouBev(Bev(0, 10, 1, 1, 0.3), Bev(0, 10, 4, 4, 1.1)), 1.0 / 16, 1e-14);
  EXPECT_NEAR(IouBev(Bev(0, 10, 4, 4, 1.1), Bev(0.2, 10.1, 1, 1, 0.3)), 1.0 / 16, 1e-14);
}

TEST(IouBev, DegenerateBoxesGiveZeroNotNan) {
  EXPECT_EQ(IouBev(Bev(0, 10, 0, 2, 0), Bev(0, 10, 4, 2, 0)), 0.0);
  EXPECT_EQ(IouBev(Bev(0, 10, 4, -2, 0), Bev(0, 10, 4, 2, 0)), 0.0);
  EXPECT_EQ(Iou3D(Bev(0, 10, 4, 2, 0, 1.6, 0), Bev(0, 10, 4, 2, 0)), 0.0);
}

TEST(IouBev, PropertiesOnRandomBoxes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int overlapping = 0;
  for (int k = 0; k < 20000; ++k) {
    const Box3D a = Bev(2 * u(rng), 10 + 2 * u(rng), 3 + 1.5 * u(rng), 1.6 + 0.5 * u(rng), 3.2 * u(rng),
                        1.6 + 0.3 * u(rng), 1.5 + 0.3 * u(rng));
    const Box3D b = Bev(2 * u(rng), 10 + 2 * u(rng), 3 + 1.5 * u(rng), 1.6 + 0.5 * u(rng), 3.2 * u(rng),
                        1.6 + 0.3 * u(rng), 1.5 + 0.3 * u(rng));
    const double ab = IouBev(a, b), ba = IouBev(b, a);
    EXPECT_NEAR(ab, ba, 1e-12);
    EXPECT_GE(ab, 0.0);
    EXPECT_LE(ab, 1.0);
    Box3D flipped = b;
    flipped.ry += M_PI;
    EXPECT_NEAR(IouBev(a, flipped), ab, 1e-12);
    EXPECT_NEAR(Iou3D(a, b), Iou3D(b, a), 1e-12);
    EXPECT_LE(Iou3D(a, b), ab + 1e-12);  // the vertical overlap can only shrink it
    overlapping += ab > 0;
  }
  EXPECT_GT(overlapping, 10000);
}

TEST(IouBev, AgreesWithMonteCarlo) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 30; ++k) {
    const Box3D a = Bev(u(rng), 10 + u(rng), 4 + u(rng), 1.8 + 0.3 * u(rng), 3.2 * u(rng));
    const Box3D b = Bev(u(rng), 10 + u(rng), 4 + u(rng), 1.8 + 0.3 * u(rng), 3.2 * u(rng));
    const double extent = 4.5;
    const int samples = 200000;
    int in_a = 0, in_b = 0, in_both = 0;
    for (int s = 0; s < samples; ++s) {
      const double px = extent * u(rng), pz = 10 + extent * u(rng);
      const bool ia = Inside(a, px, pz), ib = Inside(b, px, pz);
      in_a += ia, in_b += ib, in_both += ia && ib;
    }
    const double cell = (2 * extent) * (2 * extent) / samples;
    EXPECT_NEAR(in_a * cell, a.l * a.w, 0.03 * a.l * a.w);
    const double inter = in_both * cell;
    EXPECT_NEAR(BevIntersectionArea(a, b), inter, 0.05 + 0.03 * inter);
    const double mc_iou = in_both / static_cast<double>(in_a + in_b - in_both);
    EXPECT_NEAR(IouBev(a, b), mc_iou, 0.015);
  }
}

TEST(Iou3D, YPointsDownAndLocationIsTheBottom) {
  // Same footprint; b sits 0.75 m higher (smaller y): half of each height overlaps.
  const Box3D a = Bev(0, 10, 4, 2, 0, 1.6, 1.5);
  const Box3D b = Bev(0, 10, 4, 2, 0, 1.6 - 0.75, 1.5);
  EXPECT_NEAR(Iou3D(a, b), 0.75 / (1.5 + 1.5 - 0.75), 1e-12);
  EXPECT_EQ(IouBev(a, b), 1.0);
  // Stacked exactly on top of each other: touching faces, no volume.
  EXPECT_EQ(Iou3D(a, Bev(0, 10, 4, 2, 0, 0.1, 1.5)), 0.0);
  // Detection against a DontCare-like region: intersection over the detection's volume.
  EXPECT_NEAR(Overlap3D(Bev(0, 10, 1, 1, 0, 1.6, 1), Bev(0, 10, 4, 4, 0, 1.6, 2),
                        OverlapNormalizer::kFirst),
              1.0, 1e-12);
}

}  // namespace
}  // namespace monolss
