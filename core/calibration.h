// KITTI object calibration files: lines "KEY: v1 v2 ...". P0..P3 are 3x4 camera matrices of the
// rectified cameras (P2 = left colour camera), R0_rect the 3x3 rectifying rotation,
// Tr_velo_to_cam and Tr_imu_to_velo 3x4 rigid transforms. Each may also be given as a full
// 4x4 matrix (16 values, last row 0 0 0 1). The tracking benchmark's names R_rect, Tr_velo_cam and
// Tr_imu_velo are accepted as aliases. Unknown keys are ignored.
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Core>

#include "monolss/core/box3d.h"

namespace monolss {

using RigidTransform = Eigen::Matrix<double, 3, 4>;

struct Calibration {
  ProjectionMatrix P[4] = {ProjectionMatrix::Zero(), ProjectionMatrix::Zero(),
                           ProjectionMatrix::Zero(), ProjectionMatrix::Zero()};
  Eigen::Matrix3d R0_rect = Eigen::Matrix3d::Identity();
  RigidTransform Tr_velo_to_cam = RigidTransform::Zero();
  RigidTransform Tr_imu_to_velo = RigidTransform::Zero();

  // Which entries the file held.
  bool has_P[4] = {false, false, false, false};
  bool has_R0_rect = false;
  bool has_Tr_velo_to_cam = false;
  bool has_Tr_imu_to_velo = false;

  const ProjectionMatrix& P2() const { return P[2]; }

  // A LiDAR point into the rectified camera frame: R0_rect * Tr_velo_to_cam * X.
  Eigen::Vector3d VeloToRect(const Eigen::Vector3d& X) const;
};

// Parses calibration text; P2 is required, the other entries are optional.
Calibration ParseCalibration(std::string_view text, const std::string& source);
Calibration ReadCalibrationFile(const std::string& path);
// P2 alone (a matrix from memory) with a file's checks: finite, a plausible camera in KITTI's
// form. `source` names it in errors.
Calibration CalibrationFromP2(const ProjectionMatrix& P2, const std::string& source);

// The KITTI layout: every entry as 12 (or 9 for R0_rect) values in %.12e.
std::string FormatCalibration(const Calibration& calib);
void WriteCalibrationFile(const std::string& path, const Calibration& calib);

}  // namespace monolss
