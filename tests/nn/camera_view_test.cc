// The virtual camera (camera_view.h), in halves that do not depend on trained weights:
//  (a) the network input of (image, K) and of (the image resized by s, sK) agree within the
//      resampling error of the resize, and exactly for a crop with the principal point shifted;
//  (b) decoding the same network outputs under the two cameras gives the same 3D boxes and 2D
//      boxes that map onto each other;
// the view's pixel and 3D round trips, and undistortion in the same pass against OpenCV's own
// undistortPoints.
#include "monolss/nn/detect/camera_view.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "monolss/core/error.h"
#include "monolss/core/synth/kitti_cameras.h"
#include "monolss/nn/detect/decode.h"
#include "monolss/nn/detect/preprocess.h"
#include "tests/core/test_support.h"

namespace monolss::detect {
namespace {

using Mode = VirtualCameraOptions::Mode;

VirtualCameraOptions On() {
  VirtualCameraOptions o;
  o.mode = Mode::kOn;
  return o;
}

cv::Mat KittiRgb(const std::string& id) {
  cv::Mat rgb;
  cv::cvtColor(cv::imread(testing::SharedDir() + "/kitti/training/image_2/" + id + ".png"), rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

Camera KittiCamera(const std::string& id) {
  return CameraFromCalibration(ReadCalibrationFile(testing::SharedDir() + "/kitti/training/calib/" + id + ".txt"));
}

// The camera of the image resized by s: pixel edges scale, so centres map as s (u + 0.5) - 0.5.
Camera Scaled(Camera c, double s) {
  c.fx *= s;
  c.fy *= s;
  c.cx = s * (c.cx + 0.5) - 0.5;
  c.cy = s * (c.cy + 0.5) - 0.5;
  return c;
}

TEST(CameraView, KittiCamerasTakeTheOfficialPath) {
  for (const synth::KittiCamera& k : synth::KittiCameras()) {
    const CameraView v = MakeCameraView(CameraFromCalibration(k.calib), k.width, k.height, {});
    EXPECT_TRUE(v.IsOfficial()) << k.day;
    EXPECT_EQ(InputToUserAffine(v, 1280, 384), InverseAffine(k.width / 2.0, k.height / 2.0, k.width)) << k.day;
  }
  // A quarter-size image with its camera scaled: scale_depth undoes the resize to the input, not
  // the focal length.
  const synth::KittiCamera& k = synth::KittiCameras()[0];
  EXPECT_TRUE(MakeCameraView(Scaled(CameraFromCalibration(k.calib), 0.25), 310, 93, {}).is_virtual);
  // A 400-pixel crop with KITTI's focal: the official path.
  EXPECT_FALSE(MakeCameraView(CameraFromCalibration(k.calib), 400, 160, {}).is_virtual);
  VirtualCameraOptions off;
  off.mode = Mode::kOff;
  EXPECT_FALSE(MakeCameraView(Scaled(CameraFromCalibration(k.calib), 0.25), 310, 93, off).is_virtual);
}

TEST(CameraView, PixelsAnd3dBoxesRoundTrip) {
  const Camera user = ParseIntrinsics("1402.5,1398,955.25,541.75");
  const CameraView v = MakeCameraView(user, 1920, 1080, {});
  ASSERT_TRUE(v.is_virtual);
  EXPECT_EQ(v.view.fx, 721.5377);
  double worst_pixel = 0, worst_projection = 0;
  for (double u = -50; u < 2000; u += 97.3) {
    for (double w = -20; w < 1100; w += 55.1) {
      const Eigen::Vector2d p(u, w);
      worst_pixel = std::max(worst_pixel, (v.ToUser(v.ToView(p)) - p).norm());
    }
  }
  // 3D box corners: projected by the user's camera and mapped to the view, or projected by the
  // view's camera, land on the same pixel.
  const Box3D box{1.5, 1.6, 3.9, -4.2, 1.65, 17.3, 0.7};
  const Eigen::Matrix<double, 3, 8> corners = BoxCorners(box);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector2d in_user = *ProjectPoint(user.P2(), corners.col(i));
    const Eigen::Vector2d in_view = *ProjectPoint(v.view.P2(), corners.col(i));
    worst_projection = std::max(worst_projection, (v.ToView(in_user) - in_view).norm());
  }
  EXPECT_LT(worst_pixel, 1e-9);
  EXPECT_LT(worst_projection, 1e-9);
  std::printf("round trips: pixels %.2e px, projected 3D box corners %.2e px\n", worst_pixel, worst_projection);
}

TEST(CameraView, KittiP2OffsetKeepsThe3dFrame) {
  // P2 = K [I | t]: the view's 4th column is K_view t, so a 3D point projects consistently.
  const synth::KittiCamera& k = synth::KittiCameras()[0];
  const Camera user = CameraFromCalibration(k.calib);
  const CameraView v = MakeCameraView(user, 400, 160, On());
  const Eigen::Vector3d X(3.1, 1.2, 25.0);
  EXPECT_LT((v.ToView(*ProjectPoint(user.P2(), X)) - *ProjectPoint(v.view.P2(), X)).norm(), 1e-9);
}

// Mean and largest absolute difference of two 8-bit inputs over the pixels where `mask` is set.
struct Difference {
  double mean = 0;
  int max = 0;
  double share_above_8 = 0;
};
Difference Compare(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  Difference d;
  int64_t n = 0, above = 0, sum = 0;
  for (int y = 0; y < diff.rows; ++y) {
    for (int x = 0; x < diff.cols; ++x) {
      if (!mask.at<uchar>(y, x)) continue;
      for (int c = 0; c < 3; ++c) {
        const int v = diff.at<cv::Vec3b>(y, x)[c];
        sum += v;
        d.max = std::max(d.max, v);
        above += v > 8;
        ++n;
      }
    }
  }
  d.mean = n ? static_cast<double>(sum) / n : 0;
  d.share_above_8 = n ? static_cast<double>(above) / n : 0;
  return d;
}

// The input pixels whose bilinear footprint lies inside [x0, x1) x [y0, y1) of the user image.
cv::Mat FootprintInside(const CameraView& v, int x0, int y0, int x1, int y1) {
  const cv::Mat map = InputSampleMap(v, 1280, 384);
  cv::Mat mask(384, 1280, CV_8U, cv::Scalar(0));
  for (int y = 0; y < 384; ++y) {
    for (int x = 0; x < 1280; ++x) {
      const cv::Vec2f e = map.at<cv::Vec2f>(y, x);
      const double xi = std::floor(e[0] - 0.5), yi = std::floor(e[1] - 0.5);
      mask.at<uchar>(y, x) = xi >= x0 && xi + 1 < x1 && yi >= y0 && yi + 1 < y1;
    }
  }
  return mask;
}

TEST(CameraViewEquivariance, InputOfAResizedImageAgreesWithinTheResizeError) {
  MONOLSS_REQUIRE_SHARED();
  const cv::Mat rgb = KittiRgb("000001");
  const Camera camera = KittiCamera("000001");
  const CameraView v = MakeCameraView(camera, rgb.cols, rgb.rows, On());
  const Preprocessed base = PreprocessView(rgb, v, 1280, 384);
  for (double s : {0.5, 0.75, 1.5}) {
    cv::Mat resized;
    cv::resize(rgb, resized, cv::Size(), s, s, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    // The exact scale of the rounded size.
    const double sx = static_cast<double>(resized.cols) / rgb.cols;
    Camera scaled = Scaled(camera, sx);
    scaled.fy = camera.fy * resized.rows / rgb.rows;
    scaled.cy = (camera.cy + 0.5) * resized.rows / rgb.rows - 0.5;
    const CameraView vs = MakeCameraView(scaled, resized.cols, resized.rows, On());
    // The same view: the virtual camera does not depend on the image's scale.
    EXPECT_NEAR(vs.view.cx, v.view.cx, 1e-9);
    EXPECT_EQ(vs.view.fx, v.view.fx);
    const cv::Mat inside = FootprintInside(v, 1, 1, rgb.cols - 1, rgb.rows - 1);
    const Difference d = Compare(base.rgb_u8, PreprocessView(resized, vs, 1280, 384).rgb_u8, inside);
    // The principal point scaled as s * cx (half a pixel off): measurably worse.
    Camera naive = scaled;
    naive.cx = camera.cx * sx;
    naive.cy = camera.cy * resized.rows / rgb.rows;
    const Difference off = Compare(
        base.rgb_u8, PreprocessView(resized, MakeCameraView(naive, resized.cols, resized.rows, On()), 1280, 384).rgb_u8,
        inside);
    std::printf("s = %.2f: mean |difference| %.2f levels (%.2f with cx scaled as s cx), max %d, %.2f %% above 8 levels\n",
                s, d.mean, off.mean, d.max, 100 * d.share_above_8);
    // Measured on 000001: 0.5: 4.25, 0.75: 2.77, 1.5: 1.42 levels on average, 13.7 / 7.8 / 2.9 %
    // above 8 levels: the resize's own smoothing of KITTI's sharp edges.
    EXPECT_LT(d.mean, s == 0.5 ? 5.0 : s == 0.75 ? 3.5 : 2.0) << s;
    EXPECT_LT(d.share_above_8, s == 0.5 ? 0.16 : s == 0.75 ? 0.10 : 0.04) << s;
    EXPECT_LT(d.mean, off.mean) << s;
  }
}

TEST(CameraViewEquivariance, InputOfACropIsExact) {
  MONOLSS_REQUIRE_SHARED();
  const cv::Mat rgb = KittiRgb("000002");
  Camera camera = KittiCamera("000002");
  camera.fx = camera.fy = 903.25;  // a camera the virtual one rescales
  const CameraView v = MakeCameraView(camera, rgb.cols, rgb.rows, {});
  ASSERT_TRUE(v.is_virtual);
  const cv::Rect crop(96, 24, 1000, 320);
  Camera cropped = camera;
  cropped.cx -= crop.x;
  cropped.cy -= crop.y;
  const CameraView vc = MakeCameraView(cropped, crop.width, crop.height, {});
  const cv::Mat a = PreprocessView(rgb, v, 1280, 384).rgb_u8;
  const cv::Mat b = PreprocessView(rgb(crop).clone(), vc, 1280, 384).rgb_u8;
  const cv::Mat inside = FootprintInside(v, crop.x, crop.y, crop.x + crop.width, crop.y + crop.height);
  const Difference d = Compare(a, b, inside);
  EXPECT_GT(cv::countNonZero(inside), 1280 * 384 / 3);
  EXPECT_EQ(d.max, 0);
}

TEST(CameraViewEquivariance, DecodingUnderTwoCamerasGivesTheSameBoxes) {
  DetRow row{};
  row[0] = 1;           // Car
  row[1] = 0.8f;        // heatmap score
  row[2] = 101.3f;      // 2D centre, output grid
  row[3] = 47.6f;
  row[4] = 9.5f;        // 2D size, output grid
  row[5] = 6.25f;
  row[6 + 4] = 3.0f;    // heading bin 4 ...
  row[18 + 4] = 0.1f;   // ... and its residual
  row[30] = 0.05f;      // size residual
  row[33] = 100.8f;     // projected 3D centre, output grid
  row[34] = 48.9f;
  row[35] = 23.5f;      // depth
  row[36] = 0.7f;
  const std::array<std::array<double, 3>, 3> means = {{{1.76, 0.66, 0.84}, {1.53, 1.63, 3.88}, {1.74, 0.6, 1.76}}};
  const auto p2_of = [](const Camera& c) {
    std::array<float, 12> p;
    const ProjectionMatrix P = c.P2();
    for (int i = 0; i < 12; ++i) p[i] = static_cast<float>(P(i / 4, i % 4));
    return p;
  };
  const auto decode = [&](const CameraView& v) {
    return *DecodeDetRow(row, p2_of(v.view), v.view_width / 320.0, v.view_height / 96.0, 0.2, means);
  };
  const Camera camera = ParseIntrinsics("1000,1000,960,540");
  for (double s : {0.5, 0.75, 1.5}) {
    // Through the virtual camera: the same view, so the same 3D box; 2D boxes scale by s.
    const CameraView v = MakeCameraView(camera, 1920, 1080, On());
    const CameraView vs = MakeCameraView(Scaled(camera, s), static_cast<int>(1920 * s), static_cast<int>(1080 * s), On());
    const DecodedBox a = decode(v), b = decode(vs);
    EXPECT_NEAR(a.x, b.x, 1e-9);
    EXPECT_NEAR(a.y, b.y, 1e-9);
    EXPECT_NEAR(a.z, b.z, 1e-9);
    EXPECT_NEAR(a.ry, b.ry, 1e-9);
    EXPECT_NEAR(a.alpha, b.alpha, 1e-9);
    const Box2D ua = v.BoxToUser({a.x1, a.y1, a.x2, a.y2}), ub = vs.BoxToUser({b.x1, b.y1, b.x2, b.y2});
    EXPECT_NEAR(s * (ua.x1 + 0.5) - 0.5, ub.x1, 1e-6) << s;
    EXPECT_NEAR(s * (ua.y2 + 0.5) - 0.5, ub.y2, 1e-6) << s;
    // Without it (the official decoding of an image and its resized copy, with the official
    // ratio convention cx' = s cx): 3D boxes agree to float rounding of P2.
    VirtualCameraOptions off;
    off.mode = Mode::kOff;
    Camera k = camera, ks = camera;
    ks.fx *= s, ks.fy *= s, ks.cx *= s, ks.cy *= s;
    const CameraView o = MakeCameraView(k, 1920, 1080, off);
    const CameraView os = MakeCameraView(ks, static_cast<int>(1920 * s), static_cast<int>(1080 * s), off);
    const DecodedBox c = decode(o), d = decode(os);
    EXPECT_NEAR(c.x, d.x, 1e-5);
    EXPECT_NEAR(c.z, d.z, 1e-9);
    EXPECT_NEAR(c.ry, d.ry, 1e-6);
    EXPECT_NEAR(s * c.x2, d.x2, 1e-6);
    // The depth the network would have to predict differs: that is what the virtual camera fixes.
  }
}

TEST(CameraViewDistortion, SamplesWhereOpenCvUndistortsTo) {
  Camera camera = ParseIntrinsics("1400,1410,960,540");
  camera.distortion = {-0.3, 0.1, 1e-3, -5e-4, 0};
  const CameraView v = MakeCameraView(camera, 1920, 1080, {});
  const cv::Mat map = InputSampleMap(v, 1280, 384);
  const std::array<double, 6> m = InputToUserAffine(v, 1280, 384);
  std::vector<cv::Point2f> distorted;
  std::vector<cv::Point2d> want;
  for (int y = 0; y < 384; y += 17) {
    for (int x = 0; x < 1280; x += 31) {
      const cv::Vec2f e = map.at<cv::Vec2f>(y, x);
      if (e[0] < 0 || e[0] >= 1920 || e[1] < 0 || e[1] >= 1080) continue;
      distorted.emplace_back(e[0] - 0.5f, e[1] - 0.5f);  // pixel centres
      want.emplace_back(m[0] * (x + 0.5) + m[2] - 0.5, m[4] * (y + 0.5) + m[5] - 0.5);
    }
  }
  ASSERT_GT(distorted.size(), 500u);
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  std::vector<cv::Point2f> undistorted;
  cv::undistortPoints(distorted, undistorted, K, camera.distortion, cv::noArray(), K,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
  double worst = 0, moved = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    worst = std::max(worst, std::hypot(undistorted[i].x - want[i].x, undistorted[i].y - want[i].y));
    moved = std::max(moved, std::hypot(distorted[i].x - want[i].x, distorted[i].y - want[i].y));
  }
  std::printf("undistortion: %zu points, largest shift by the lens %.1f px, largest disagreement %.4f px\n",
              want.size(), moved, worst);
  EXPECT_GT(moved, 10);      // the lens matters here
  EXPECT_LT(worst, 2e-3);    // float maps: ~1e-4 of 2000 px
}

TEST(CameraViewDistortion, WithoutDistortionTheMapIsTheAffine) {
  const Camera camera = ParseIntrinsics("1400,1410,960,540");
  const CameraView v = MakeCameraView(camera, 1920, 1080, {});
  cv::Mat image(1080, 1920, CV_8UC3);
  cv::randu(image, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2);
  const cv::Mat affine = PilAffineBilinear(image, InputToUserAffine(v, 1280, 384), 1280, 384);
  const cv::Mat remapped = PilRemapBilinear(image, InputSampleMap(v, 1280, 384));
  const Difference d = Compare(affine, remapped, cv::Mat(384, 1280, CV_8U, cv::Scalar(1)));
  EXPECT_LE(d.max, 1);  // float sample positions
  EXPECT_LT(d.mean, 0.01);
}

TEST(CameraViewDistortion, ALensThatLeavesTooLittleOfTheImageIsRefused) {
  Camera camera = ParseIntrinsics("1400,1410,960,540");
  camera.distortion = {-0.3, 0.1, 1e-3, -5e-4, 0};  // a real wide-angle lens: kept
  EXPECT_EQ(DistortionProblem(camera, 1920, 1080), "");
  camera.distortion = {1e10, 0, 0, 0};  // all but the centre maps far outside: a black view
  const std::string problem = DistortionProblem(camera, 1920, 1080);
  EXPECT_EQ(problem.rfind("the lens distortion leaves only ", 0), 0u) << problem;
  EXPECT_NE(problem.find("(at least 50% needed)"), std::string::npos) << problem;
  try {
    MakeCameraView(camera, 1920, 1080, {});
    ADD_FAILURE() << "the view was made";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera: the lens distortion leaves only"), std::string::npos) << e.what();
  }
  camera.distortion.clear();
  EXPECT_EQ(DistortionProblem(camera, 1920, 1080), "");
}

}  // namespace
}  // namespace monolss::detect
