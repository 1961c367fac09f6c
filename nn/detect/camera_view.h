// How an image of the user's camera reaches the network. MonoLSS's depth is exp(-raw) times the
// input-to-image resize factor: resizing is undone, the focal length is not, so a KITTI-trained
// network's depths come out scaled by KITTI's focal / the image's. An image whose focal differs
// from the training camera's is seen through a virtual camera that has the training focal: it is
// mapped into that camera in the same single bilinear pass as the network's own affine, the
// network's outputs are decoded in the virtual camera (same optical centre and axes, so the 3D
// boxes are those of the user's camera), and the 2D boxes are mapped back to the user's pixels.
// Lens distortion, when the camera has any, is removed in that same pass. docs/cameras.md.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "monolss/core/box2d.h"
#include "monolss/core/camera.h"

namespace monolss::detect {

struct VirtualCameraOptions {
  enum class Mode { kAuto, kOn, kOff };
  // kAuto: on when fx or fy differs from the training camera's focal by more than
  // `auto_tolerance`. KITTI's own four cameras (707.0..721.5 px), on which the network was
  // trained, are within 2.1 % and run through the official preprocessing unchanged.
  Mode mode = Mode::kAuto;
  double auto_tolerance = 0.025;
  // The virtual camera: the training camera's focal length (KITTI's P2, 2011_09_26) on an image
  // of its size, the user's principal point placed on its principal point.
  double focal = 721.5377;
  int width = 1242, height = 375;
  double cx = 609.5593, cy = 172.854;

  std::string Validate() const;  // empty when valid
};

// "auto", "on" or "off"; throws monolss::Error("WHAT: expected auto, on or off, got 'TEXT'").
VirtualCameraOptions::Mode ParseVirtualCameraMode(const std::string& text, const std::string& what);

struct CameraView {
  bool is_virtual = false;  // false: the user's own camera (the view pixel is the user pixel)
  Camera user;              // as given (its distortion included)
  Camera view;              // the pinhole camera decoding uses, without distortion
  int view_width = 0, view_height = 0;  // the image the official preprocessing sees
  // View pixel = scale * user pixel + shift (undistorted user pixels, pixel centres).
  double scale_x = 1, scale_y = 1, shift_x = 0, shift_y = 0;

  // True when the network input is the official preprocessing of the image itself.
  bool IsOfficial() const { return !is_virtual && !user.HasDistortion(); }
  Eigen::Vector2d ToView(const Eigen::Vector2d& user_pixel) const;
  Eigen::Vector2d ToUser(const Eigen::Vector2d& view_pixel) const;
  Box2D BoxToUser(const Box2D& view_box) const;
};

// The least share of the undistorted image that must still see the image (the rest would be black):
// a lens model that keeps less is taken for wrong coefficients, not a lens.
inline constexpr double kMinDistortionCoverage = 0.5;

// Empty, or why the camera's lens distortion cannot be honoured for an image of this size: its
// undistorted view (the pixel grid UndistortImage gives) keeps less than kMinDistortionCoverage
// of its pixels inside the image. Measured on a 32x32 grid of pixels.
std::string DistortionProblem(const Camera& camera, int image_width, int image_height);

// The view of an image of the given size. Throws monolss::Error when the camera is not valid
// for the image (Camera::Problem) or the options are invalid.
CameraView MakeCameraView(const Camera& user, int image_width, int image_height,
                          const VirtualCameraOptions& options);

// The 2x3 map from network-input pixels to user-image pixels, in PIL's convention (pixel
// edges: a pixel's centre is at +0.5), for the undistorted image: the official affine of the
// view composed with the view-to-user map. For the official view it is the official affine.
std::array<double, 6> InputToUserAffine(const CameraView& view, int out_width, int out_height);

// Where each network-input pixel samples the user's (distorted) image, in PIL's convention:
// CV_32FC2 of out_height x out_width. Undistortion by OpenCV's initUndistortRectifyMap.
cv::Mat InputSampleMap(const CameraView& view, int out_width, int out_height);

// The user's image without lens distortion, on the same pixel grid (for pictures); the image
// itself when the camera has no distortion.
cv::Mat UndistortImage(const cv::Mat& image, const Camera& camera);

}  // namespace monolss::detect
