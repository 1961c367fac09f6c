#include "monolss/core/box3d.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace monolss {

Eigen::Matrix<double, 3, 8> BoxCorners(const Box3D& box) {
  const double c = std::cos(box.ry), s = std::sin(box.ry);
  const double dl[8] = {1, 1, -1, -1, 1, 1, -1, -1};
  const double dw[8] = {1, -1, -1, 1, 1, -1, -1, 1};
  Eigen::Matrix<double, 3, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const double ox = dl[i] * box.l / 2, oz = dw[i] * box.w / 2;
    const double oy = i < 4 ? 0.0 : -box.h;
    // Rotation about y: x' = c x + s z, z' = -s x + c z.
    corners(0, i) = c * ox + s * oz + box.x;
    corners(1, i) = oy + box.y;
    corners(2, i) = -s * ox + c * oz + box.z;
  }
  return corners;
}

std::optional<Eigen::Vector2d> ProjectPoint(const ProjectionMatrix& P, const Eigen::Vector3d& X) {
  const Eigen::Vector3d uvw = P.leftCols<3>() * X + P.col(3);
  if (!(uvw.z() > 0)) return std::nullopt;
  return Eigen::Vector2d(uvw.x() / uvw.z(), uvw.y() / uvw.z());
}

std::optional<Box2D> ProjectedImageBox(const Box3D& box, const ProjectionMatrix& P, int width,
                                       int height, double near_z) {
  const Eigen::Matrix<double, 3, 8> corners = BoxCorners(box);
  // The 12 edges of the box: bottom ring, top ring, verticals.
  static constexpr int kEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                        {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  std::vector<Eigen::Vector3d> visible;
  for (int i = 0; i < 8; ++i) {
    if (corners(2, i) >= near_z) visible.push_back(corners.col(i));
  }
  for (const auto& edge : kEdges) {
    const Eigen::Vector3d a = corners.col(edge[0]), b = corners.col(edge[1]);
    if ((a.z() < near_z) != (b.z() < near_z)) {
      const double t = (near_z - a.z()) / (b.z() - a.z());
      visible.push_back(a + t * (b - a));
    }
  }
  if (visible.empty()) return std::nullopt;
  double x1 = INFINITY, y1 = INFINITY, x2 = -INFINITY, y2 = -INFINITY;
  for (const Eigen::Vector3d& X : visible) {
    const std::optional<Eigen::Vector2d> uv = ProjectPoint(P, X);
    if (!uv) continue;
    x1 = std::min(x1, uv->x());
    y1 = std::min(y1, uv->y());
    x2 = std::max(x2, uv->x());
    y2 = std::max(y2, uv->y());
  }
  const double max_x = width - 1, max_y = height - 1;
  if (!(x1 <= max_x && y1 <= max_y && x2 >= 0 && y2 >= 0)) return std::nullopt;
  return Box2D{std::clamp(x1, 0.0, max_x), std::clamp(y1, 0.0, max_y), std::clamp(x2, 0.0, max_x),
               std::clamp(y2, 0.0, max_y)};
}

double WrapAngle(double angle) {
  double wrapped = std::fmod(angle + M_PI, 2 * M_PI);
  if (wrapped < 0) wrapped += 2 * M_PI;
  return wrapped - M_PI;
}

double AlphaFromRotationY(double ry, double x, double z) {
  return WrapAngle(ry - std::atan2(x, z));
}

double RotationYFromAlpha(double alpha, double x, double z) {
  return WrapAngle(alpha + std::atan2(x, z));
}

}  // namespace monolss
