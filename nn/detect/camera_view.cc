#include "monolss/nn/detect/camera_view.h"

#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "monolss/core/error.h"
#include "monolss/nn/detect/preprocess.h"

namespace monolss::detect {
namespace {

cv::Matx33d CameraMatrix(const Camera& c) { return cv::Matx33d(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1); }

}  // namespace

std::string VirtualCameraOptions::Validate() const {
  if (!(focal >= 10 && focal <= 1e5)) return "the virtual focal length must be 10..100000 pixels";
  if (!(auto_tolerance >= 0 && auto_tolerance < 1)) return "the auto tolerance must be in [0, 1)";
  if (width < 32 || height < 32 || width > 16384 || height > 16384) return "the virtual image size must be 32..16384";
  if (!(cx >= 0 && cx <= width && cy >= 0 && cy <= height)) return "the virtual principal point must lie in its image";
  return "";
}

VirtualCameraOptions::Mode ParseVirtualCameraMode(const std::string& text, const std::string& what) {
  using Mode = VirtualCameraOptions::Mode;
  if (text == "auto") return Mode::kAuto;
  if (text == "on") return Mode::kOn;
  if (text == "off") return Mode::kOff;
  throw Error(what + ": expected auto, on or off, got '" + text + "'");
}

Eigen::Vector2d CameraView::ToView(const Eigen::Vector2d& p) const {
  return {scale_x * p.x() + shift_x, scale_y * p.y() + shift_y};
}

Eigen::Vector2d CameraView::ToUser(const Eigen::Vector2d& p) const {
  return {(p.x() - shift_x) / scale_x, (p.y() - shift_y) / scale_y};
}

Box2D CameraView::BoxToUser(const Box2D& b) const {
  if (!is_virtual) return b;
  const Eigen::Vector2d a = ToUser({b.x1, b.y1}), c = ToUser({b.x2, b.y2});
  return Box2D{a.x(), a.y(), c.x(), c.y()};
}

std::string DistortionProblem(const Camera& camera, int image_width, int image_height) {
  if (!camera.HasDistortion()) return "";
  constexpr int kGrid = 32;
  std::vector<cv::Point3d> rays;  // the grid's undistorted pixels as rays of the pinhole camera
  for (int j = 0; j < kGrid; ++j) {
    for (int i = 0; i < kGrid; ++i) {
      const double u = (i + 0.5) * image_width / kGrid, v = (j + 0.5) * image_height / kGrid;
      rays.emplace_back((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
    }
  }
  std::vector<cv::Point2d> seen;  // where each of them lies in the distorted image
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CameraMatrix(camera), camera.distortion, seen);
  int inside = 0;
  for (const cv::Point2d& p : seen) {
    inside += std::isfinite(p.x) && std::isfinite(p.y) && p.x >= 0 && p.x <= image_width && p.y >= 0 &&
              p.y <= image_height;
  }
  const double coverage = static_cast<double>(inside) / (kGrid * kGrid);
  if (coverage >= kMinDistortionCoverage) return "";
  return "the lens distortion leaves only " + std::to_string(static_cast<int>(std::lround(coverage * 100))) +
         "% of the undistorted image inside the image (at least " +
         std::to_string(static_cast<int>(kMinDistortionCoverage * 100)) +
         "% needed): the coefficients look wrong, or belong to another lens model";
}

CameraView MakeCameraView(const Camera& user, int image_width, int image_height,
                          const VirtualCameraOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty()) throw Error("virtual camera: " + problem);
  if (const std::string problem = user.Problem(image_width, image_height); !problem.empty()) {
    throw Error("camera: " + problem);
  }
  if (const std::string problem = DistortionProblem(user, image_width, image_height); !problem.empty()) {
    throw Error("camera: " + problem);
  }
  CameraView v;
  v.user = user;
  v.view = user;
  v.view.distortion.clear();
  v.view.width = v.view_width = image_width;
  v.view.height = v.view_height = image_height;
  // The network's depth is exp(-raw) * scale_depth, where scale_depth undoes the resize to the
  // input but nothing undoes the focal length: depths scale with training focal / image focal.
  const bool differs = std::abs(user.fx / options.focal - 1) > options.auto_tolerance ||
                       std::abs(user.fy / options.focal - 1) > options.auto_tolerance;
  v.is_virtual = options.mode == VirtualCameraOptions::Mode::kOn ||
                 (options.mode == VirtualCameraOptions::Mode::kAuto && differs);
  if (!v.is_virtual) return v;
  v.scale_x = options.focal / user.fx;
  v.scale_y = options.focal / user.fy;
  v.shift_x = options.cx - v.scale_x * user.cx;
  v.shift_y = options.cy - v.scale_y * user.cy;
  v.view.fx = v.view.fy = options.focal;
  v.view.cx = options.cx;
  v.view.cy = options.cy;
  v.view.width = v.view_width = options.width;
  v.view.height = v.view_height = options.height;
  // The same 3D frame: P2 = K [I | t] with t = K_user^-1 * (the user's 4th column).
  const Eigen::Vector3d& o = user.p2_offset;
  const double tz = o.z(), tx = (o.x() - user.cx * tz) / user.fx, ty = (o.y() - user.cy * tz) / user.fy;
  v.view.p2_offset = Eigen::Vector3d(options.focal * tx + options.cx * tz, options.focal * ty + options.cy * tz, tz);
  return v;
}

std::array<double, 6> InputToUserAffine(const CameraView& view, int out_width, int out_height) {
  const std::array<double, 6> a =
      InverseAffine(view.view_width / 2.0, view.view_height / 2.0, view.view_width, out_width, out_height);
  if (!view.is_virtual) return a;
  // PIL's edge coordinates: user edge = (view edge - 0.5 - shift) / scale + 0.5.
  return {a[0] / view.scale_x, a[1] / view.scale_x, (a[2] - 0.5 - view.shift_x) / view.scale_x + 0.5,
          a[3] / view.scale_y, a[4] / view.scale_y, (a[5] - 0.5 - view.shift_y) / view.scale_y + 0.5};
}

cv::Mat InputSampleMap(const CameraView& view, int out_width, int out_height) {
  const std::array<double, 6> m = InputToUserAffine(view, out_width, out_height);
  cv::Mat map(out_height, out_width, CV_32FC2);
  if (!view.user.HasDistortion()) {
    for (int y = 0; y < out_height; ++y) {
      cv::Vec2f* row = map.ptr<cv::Vec2f>(y);
      for (int x = 0; x < out_width; ++x) {
        const double xo = x + 0.5, yo = y + 0.5;
        row[x] = cv::Vec2f(static_cast<float>(m[0] * xo + m[1] * yo + m[2]),
                           static_cast<float>(m[3] * xo + m[4] * yo + m[5]));
      }
    }
    return map;
  }
  // Input pixel (x, y) sees the undistorted user pixel (pixel centres) m(x + 0.5, y + 0.5) - 0.5,
  // an axis-aligned affine of (x, y): that is the "new camera" of initUndistortRectifyMap.
  const Camera& u = view.user;
  const double ax = m[0], bx = m[2] + 0.5 * m[0] - 0.5, ay = m[4], by = m[5] + 0.5 * m[4] - 0.5;
  const cv::Matx33d input_camera(u.fx / ax, 0, (u.cx - bx) / ax, 0, u.fy / ay, (u.cy - by) / ay, 0, 0, 1);
  cv::Mat map_x, map_y;
  cv::initUndistortRectifyMap(CameraMatrix(u), u.distortion, cv::noArray(), input_camera, cv::Size(out_width, out_height),
                              CV_32FC1, map_x, map_y);
  for (int y = 0; y < out_height; ++y) {
    cv::Vec2f* row = map.ptr<cv::Vec2f>(y);
    const float* mx = map_x.ptr<float>(y);
    const float* my = map_y.ptr<float>(y);
    for (int x = 0; x < out_width; ++x) row[x] = cv::Vec2f(mx[x] + 0.5f, my[x] + 0.5f);
  }
  return map;
}

cv::Mat UndistortImage(const cv::Mat& image, const Camera& camera) {
  if (!camera.HasDistortion()) return image;
  cv::Mat out;
  cv::undistort(image, out, CameraMatrix(camera), camera.distortion);
  return out;
}

}  // namespace monolss::detect
