// A 3D box in KITTI's rectified camera frame (x right, y down, z forward): dimensions (h, w, l),
// the centre of the BOTTOM face (x, y, z), and the yaw ry about the camera's y axis.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "monolss/core/box2d.h"

namespace monolss {

struct Box3D {
  double h = 0, w = 0, l = 0;
  double x = 0, y = 0, z = 0;
  double ry = 0;
};

using ProjectionMatrix = Eigen::Matrix<double, 3, 4>;

// The 8 corners as columns, in the devkit's order: the bottom face (y = box.y) first,
// corners at (+l/2, +w/2), (+l/2, -w/2), (-l/2, -w/2), (-l/2, +w/2) in the object frame,
// then the top face (y = box.y - h) in the same order.
Eigen::Matrix<double, 3, 8> BoxCorners(const Box3D& box);

// Pixel coordinates of a camera-frame point; nullopt when the point is not in front of the camera.
std::optional<Eigen::Vector2d> ProjectPoint(const ProjectionMatrix& P, const Eigen::Vector3d& X);

// The 2D box of the projected 3D box, clipped to the image [0, width-1] x [0, height-1].
// Parts of the box behind the near plane (z < near_z) are cut off before projecting, so boxes
// that straddle the camera plane still give the right image extent. nullopt when nothing of the
// box is in front of the camera or the projection misses the image.
std::optional<Box2D> ProjectedImageBox(const Box3D& box, const ProjectionMatrix& P, int width,
                                       int height, double near_z = 0.1);

// Wraps an angle to [-pi, pi).
double WrapAngle(double angle);

// KITTI's observation angle: alpha = ry - atan2(x, z), wrapped to [-pi, pi).
double AlphaFromRotationY(double ry, double x, double z);
double RotationYFromAlpha(double alpha, double x, double z);

}  // namespace monolss
