// Cameras as users give them: --intrinsics text, OpenCV and ROS camera YAML, KITTI P2; and the
// checks that refuse cameras that cannot be right for an image.
#include "monolss/core/camera.h"

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

using testing::ErrorMessageOf;

// What OpenCV's calibration sample (and cv::FileStorage) writes.
const char kOpenCvYaml[] =
    "%YAML:1.0\n"
    "---\n"
    "image_width: 1920\n"
    "image_height: 1080\n"
    "camera_matrix: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 1.4e+03, 0., 9.6e+02, 0., 1.41e+03, 5.4e+02, 0., 0., 1. ]\n"
    "distortion_coefficients: !!opencv-matrix\n"
    "   rows: 5\n"
    "   cols: 1\n"
    "   dt: d\n"
    "   data: [ -0.3, 0.1, 1e-3, -5e-4, 0. ]\n";

// ROS camera_info_manager's file.
const char kRosYaml[] =
    "image_width: 640\n"
    "image_height: 480\n"
    "camera_name: front\n"
    "camera_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [500, 0, 320.5, 0, 505, 240.25, 0, 0, 1]\n"
    "distortion_model: plumb_bob\n"
    "distortion_coefficients:\n"
    "  rows: 1\n"
    "  cols: 5\n"
    "  data: [0.05, -0.01, 0, 0, 0]\n"
    "rectification_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";

TEST(Camera, ParsesIntrinsicsWithCommasOrSpaces) {
  const Camera c = ParseIntrinsics("1000.5,999,960,540.25");
  EXPECT_EQ(c.fx, 1000.5);
  EXPECT_EQ(c.fy, 999);
  EXPECT_EQ(c.cx, 960);
  EXPECT_EQ(c.cy, 540.25);
  EXPECT_EQ(c.width, 0);
  EXPECT_FALSE(c.HasDistortion());
  EXPECT_EQ(ParseIntrinsics("700 700 600 180").cx, 600);
  EXPECT_EQ(ErrorMessageOf([] { ParseIntrinsics("700,700,600"); }),
            "--intrinsics '700,700,600': expected fx,fy,cx,cy (4 numbers, pixels), found 3");
  EXPECT_EQ(ErrorMessageOf([] { ParseIntrinsics("700,700,600,1e999", "--camera"); }),
            "--camera: cy '1e999' is not a finite number");
}

TEST(Camera, ReadsOpenCvYaml) {
  const Camera c = ParseCameraYaml(kOpenCvYaml, "cam.yml");
  EXPECT_EQ(c.fx, 1400);
  EXPECT_EQ(c.fy, 1410);
  EXPECT_EQ(c.cx, 960);
  EXPECT_EQ(c.cy, 540);
  EXPECT_EQ(c.width, 1920);
  EXPECT_EQ(c.height, 1080);
  EXPECT_EQ(c.distortion, (std::vector<double>{-0.3, 0.1, 1e-3, -5e-4, 0}));
  EXPECT_TRUE(c.HasDistortion());
  EXPECT_EQ(c.Problem(1920, 1080), "");
}

TEST(Camera, ReadsRosYaml) {
  const Camera c = ParseCameraYaml(kRosYaml, "front.yaml");
  EXPECT_EQ(c.fx, 500);
  EXPECT_EQ(c.fy, 505);
  EXPECT_EQ(c.cx, 320.5);
  EXPECT_EQ(c.cy, 240.25);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.distortion.size(), 5u);
  EXPECT_NE(c.Problem(1280, 960).find("calibrated for 640x480 images, but the image is 1280x960"), std::string::npos);
}

TEST(Camera, YamlErrorsNameTheLineAndField) {
  std::string bad = kRosYaml;
  bad.replace(bad.find("320.5"), 5, "abc");
  EXPECT_EQ(ErrorMessageOf([&] { ParseCameraYaml(bad, "f.yaml"); }),
            "f.yaml:7: field camera_matrix value 3: 'abc' is not a number");
  bad = kRosYaml;
  bad.replace(bad.find("plumb_bob"), 9, "equidistant");
  EXPECT_NE(ErrorMessageOf([&] { ParseCameraYaml(bad, "f.yaml"); }).find("f.yaml:8: field distortion_model: 'equidistant'"),
            std::string::npos);
  bad = kRosYaml;
  bad.replace(bad.find("[500, 0, 320.5"), 14, "[-500, 0, 320.5");
  EXPECT_NE(ErrorMessageOf([&] { ParseCameraYaml(bad, "f.yaml"); }).find("must be positive"), std::string::npos);
  EXPECT_EQ(ErrorMessageOf([] { ParseCameraYaml("camera_matrix: [700, 0, 300, 0, 700, 200, 0, 0, 1]\nimage_width: 5\n", "f.yaml"); }),
            "f.yaml: give both image_width and image_height, or neither");
  EXPECT_EQ(ErrorMessageOf([] { ParseCameraYaml("a: 1\n", "f.yaml"); }), "f.yaml: no camera_matrix (or K) entry");
  EXPECT_NE(ErrorMessageOf([] { ParseCameraYaml("camera_matrix: [1, 2\n", "f.yaml"); }).find("f.yaml:"), std::string::npos);
  EXPECT_NE(ErrorMessageOf([] { ParseCameraYaml("camera_matrix: [700, 1, 300, 0, 700, 200, 0, 0, 1]\n", "f.yaml"); })
                .find("expected [fx 0 cx; 0 fy cy; 0 0 1]"),
            std::string::npos);
}

TEST(Camera, ProblemRefusesCamerasThatCannotBeRight) {
  Camera c = ParseIntrinsics("700,700,600,180");
  EXPECT_EQ(c.Problem(1242, 375), "");
  EXPECT_EQ(c.Problem(400, 160), "");  // a crop: the principal point beyond the image
  EXPECT_NE(c.Problem(200, 60).find("lies far outside the 200x60 image"), std::string::npos);
  c.fx = -1;
  EXPECT_NE(c.Problem(1242, 375).find("must be positive"), std::string::npos);
  c.fx = std::nan("");
  EXPECT_NE(c.Problem(1242, 375).find("finite"), std::string::npos);
  c.fx = 5;
  EXPECT_NE(c.Problem(1242, 375).find("implausible"), std::string::npos);
  c.fx = 3000;
  EXPECT_NE(c.Problem(1242, 375).find("differ by more than 4x"), std::string::npos);
  c.fx = 700;
  c.distortion = {0.1, 0.2, 0.3};
  EXPECT_NE(c.Problem(1242, 375).find("3 distortion coefficients"), std::string::npos);
  c.distortion = {0.1, 0, 0, std::numeric_limits<double>::infinity()};
  EXPECT_NE(c.Problem(1242, 375).find("finite"), std::string::npos);
  EXPECT_THROW(c.CheckFor(1242, 375, "x"), Error);
}

TEST(Camera, KittiCalibrationKeepsP2) {
  MONOLSS_REQUIRE_SHARED();
  const std::string path = testing::SharedDir() + "/kitti/training/calib/000001.txt";
  const Calibration calib = ReadCalibrationFile(path);
  const Camera c = ReadCameraFile(path);
  EXPECT_EQ(c.P2(), calib.P2());
  EXPECT_EQ(CalibrationFromCamera(c).P2(), calib.P2());
  EXPECT_EQ(c.Problem(1242, 375), "");
}

TEST(Camera, ReadsYamlFiles) {
  testing::ScratchDir dir;
  EXPECT_EQ(ReadCameraFile(dir.Write("c.yml", kOpenCvYaml)).fx, 1400);
  EXPECT_NE(ErrorMessageOf([&] { ReadCameraFile(dir.path() + "/none.yml"); }).find("none.yml"), std::string::npos);
}

}  // namespace
}  // namespace monolss
