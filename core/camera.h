// A camera as users have one: pinhole intrinsics (fx, fy, cx, cy; KITTI's pixel convention,
// integer coordinates at pixel centres), optionally the image size it was calibrated for and
// OpenCV's lens distortion coefficients. Read from `--intrinsics fx,fy,cx,cy`, an OpenCV or ROS
// camera YAML (camera_matrix, distortion_coefficients, image_width, image_height), or a KITTI
// calibration file (P2; its 4th column, the rectified rig's offset, is kept).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monolss/core/box3d.h"
#include "monolss/core/calibration.h"

namespace monolss {

struct Camera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;  // the calibrated image size; 0: not known (any image)
  // OpenCV's model: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]] (4, 5, 8, 12 or 14
  // values); empty or all zero: none.
  std::vector<double> distortion;
  // P2's 4th column (KITTI: the offset of the colour camera in the rectified rig); zero for a
  // plain camera. The 3D frame is the camera's own when it is zero.
  Eigen::Vector3d p2_offset = Eigen::Vector3d::Zero();

  bool HasDistortion() const;
  // [fx 0 cx; 0 fy cy; 0 0 1] | p2_offset.
  ProjectionMatrix P2() const;
  // Empty when the camera is valid for an image of that size: fx, fy finite and in 10..1e5 px
  // within 4x of each other, the principal point in the image or at most the image's size beyond
  // its edges (a crop), the calibrated size (when
  // known) equal to the image's, finite distortion coefficients of a count OpenCV knows.
  std::string Problem(int image_width, int image_height) const;
  // Throws monolss::Error("SOURCE: PROBLEM") when Problem() is not empty.
  void CheckFor(int image_width, int image_height, const std::string& source) const;
};

// The camera of a KITTI calibration's P2 (no distortion, size unknown).
// P2's pinhole and offset. Throws Error (naming `source`) for a skewed P2: the detector and its
// camera model assume perpendicular pixel axes, so a skew would be silently dropped.
Camera CameraFromCalibration(const Calibration& calib, const std::string& source = "P2");
// A calibration whose P2 is the camera's (P0..P3 all the same; for result files and sidecars).
Calibration CalibrationFromCamera(const Camera& camera);

// The camera of a 3x3 matrix (row-major) of the form [fx 0 cx; 0 fy cy; 0 0 1]; nothing for any
// other form.
std::optional<Camera> CameraFromMatrix(const std::array<double, 9>& k);

// "fx,fy,cx,cy" (commas or spaces). Throws monolss::Error naming `option` and the field.
Camera ParseIntrinsics(const std::string& text, const std::string& option = "--intrinsics");

// An OpenCV FileStorage or ROS camera_info YAML (camera_matrix, distortion_coefficients or D,
// image_width, image_height; distortion_model plumb_bob or rational_polynomial), or, when the
// file has a "P2:" line, a KITTI calibration. Errors name the file, the line and the field.
Camera ReadCameraFile(const std::string& path);
Camera ParseCameraYaml(const std::string& text, const std::string& source);

}  // namespace monolss
