#include "monolss/core/calibration.h"

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

const char* kCalib =
    "P0: 7.215377e+02 0 6.095593e+02 0 0 7.215377e+02 1.72854e+02 0 0 0 1 0\n"
    "P1: 7.215377e+02 0 6.095593e+02 -3.875744e+02 0 7.215377e+02 1.72854e+02 0 0 0 1 0\n"
    "P2: 7.215377e+02 0 6.095593e+02 4.485728e+01 0 7.215377e+02 1.72854e+02 2.163791e-01 0 0 1 "
    "2.745884e-03\n"
    "P3: 7.215377e+02 0 6.095593e+02 -3.395242e+02 0 7.215377e+02 1.72854e+02 2.199936e+00 0 0 1 "
    "2.729905e-03\n"
    "R0_rect: 9.999239e-01 9.837760e-03 -7.445048e-03 -9.869795e-03 9.999421e-01 -4.278459e-03 "
    "7.402527e-03 4.351614e-03 9.999631e-01\n"
    "Tr_velo_to_cam: 7.533745e-03 -9.999714e-01 -6.166020e-04 -4.069766e-03 1.480249e-02 "
    "7.280733e-04 -9.998902e-01 -7.631618e-02 9.998621e-01 7.523790e-03 1.480755e-02 "
    "-2.717806e-01\n"
    "Tr_imu_to_velo: 9.999976e-01 7.553071e-04 -2.035826e-03 -8.086759e-01 -7.854027e-04 "
    "9.998898e-01 -1.482298e-02 3.195559e-01 2.024406e-03 1.482454e-02 9.998881e-01 "
    "-7.997231e-01\n";

std::string ErrorOf(const std::string& text) {
  try {
    ParseCalibration(text, "c.txt");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Calibration, ParsesEveryEntry) {
  const Calibration c = ParseCalibration(kCalib, "c.txt");
  for (bool has : c.has_P) EXPECT_TRUE(has);
  EXPECT_TRUE(c.has_R0_rect && c.has_Tr_velo_to_cam && c.has_Tr_imu_to_velo);
  EXPECT_DOUBLE_EQ(c.P2()(0, 0), 721.5377);
  EXPECT_DOUBLE_EQ(c.P2()(0, 3), 44.85728);
  EXPECT_DOUBLE_EQ(c.P2()(2, 3), 2.745884e-03);
  EXPECT_DOUBLE_EQ(c.R0_rect(2, 1), 4.351614e-03);
  EXPECT_DOUBLE_EQ(c.Tr_velo_to_cam(2, 3), -2.717806e-01);
  EXPECT_DOUBLE_EQ(c.Tr_imu_to_velo(0, 3), -8.086759e-01);
}

TEST(Calibration, VeloToRectMapsLidarForwardToCameraForward) {
  const Calibration c = ParseCalibration(kCalib, "c.txt");
  const Eigen::Vector3d p = c.VeloToRect(Eigen::Vector3d(10, 0, 0));  // 10 m ahead of the LiDAR
  EXPECT_NEAR(p.z(), 10 - 0.27, 0.05);
  EXPECT_NEAR(p.x(), 0, 0.1);
}

TEST(Calibration, AcceptsFourByFourMatricesAndTrackingAliases) {
  const std::string text =
      "P2: 700 0 600 45 0 700 170 0.2 0 0 1 0.003 0 0 0 1\n"
      "R_rect: 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"
      "Tr_velo_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0 0 0 0 1\n";
  const Calibration c = ParseCalibration(text, "c.txt");
  EXPECT_DOUBLE_EQ(c.P2()(1, 2), 170);
  EXPECT_TRUE(c.R0_rect.isIdentity());
  EXPECT_TRUE(c.has_Tr_velo_to_cam);
  EXPECT_FALSE(c.has_Tr_imu_to_velo);
}

TEST(Calibration, ToleratesCrlfAndIgnoresUnknownKeys) {
  std::string text = kCalib;
  for (size_t pos = 0; (pos = text.find('\n', pos)) != std::string::npos; pos += 2) {
    text.replace(pos, 1, "\r\n");
  }
  text += "S_rect_02: 1.242000e+03 3.750000e+02\r\n";
  EXPECT_DOUBLE_EQ(ParseCalibration(text, "c.txt").P2()(0, 0), 721.5377);
}

TEST(Calibration, ErrorsNameTheProblem) {
  EXPECT_NE(ErrorOf("P0: 1 0 0 0 0 1 0 0 0 0 1 0\n").find("c.txt: no P2"), std::string::npos);
  EXPECT_NE(ErrorOf("P2: 1 2 3\n").find("c.txt:1: P2: expected 12 values"), std::string::npos);
  EXPECT_NE(ErrorOf("P2 1 0 0 0 0 1 0 0 0 0 1 0\n").find("c.txt:1: expected 'KEY: values'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("P2: 1 0 0 0 0 1 0 0 0 0 x 0\n").find("field P2 value 11: 'x'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kCalib) + "P2: 1 0 0 0 0 1 0 0 0 0 1 0\n").find("appears twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf("P2: 1 0 0 0 0 1 0 0 0 0 1 0 1 1 1 1\n").find("last row"), std::string::npos);
}

TEST(Calibration, CamerasThatCannotBeRealAreRefusedNamingTheLine) {
  const std::string before = "P0: 700 0 600 0 0 700 170 0 0 0 1 0\n";  // P2 on line 2
  auto error = [&](const std::string& p2) { return ErrorOf(before + "P2: " + p2 + "\n"); };
  EXPECT_EQ(error("700 0 600 45 0 700 170 0.2 0 0 1 0.003"), "");
  EXPECT_NE(error("0 0 600 45 0 0 170 0.2 0 0 1 0.003").find("c.txt:2: P2: focal lengths fx = 0.000000, fy = 0.000000 must be positive"),
            std::string::npos);
  EXPECT_NE(error("-700 0 600 45 0 700 170 0.2 0 0 1 0.003").find("must be positive"), std::string::npos);
  EXPECT_NE(error("1 0 600 45 0 1 170 0.2 0 0 1 0.003").find("implausible"), std::string::npos);
  EXPECT_NE(error("1e300 0 600 45 0 1e300 170 0.2 0 0 1 0.003").find("implausible"), std::string::npos);
  EXPECT_NE(error("700 0 600 45 0 70 170 0.2 0 0 1 0.003").find("differ by more than 4x"), std::string::npos);
  EXPECT_NE(error("700 0 600 45 0 700 170 0.2 0 0 0 0").find("KITTI's form"), std::string::npos);  // singular
  EXPECT_NE(error("700 0 600 45 0 700 170 0.2 0 1 1 0").find("KITTI's form"), std::string::npos);
  EXPECT_NE(error("700 0 1e9 45 0 700 170 0.2 0 0 1 0").find("principal point"), std::string::npos);
  EXPECT_NE(error("700 0 600 45 0 700 170 1e-400 0 0 1 0").find("underflows"), std::string::npos);
  EXPECT_NE(error("700 0 600 45 0 700 170 1e400 0 0 1 0").find("overflows"), std::string::npos);
}

TEST(Calibration, AByteOrderMarkIsStrippedNotTakenForPartOfTheFirstKey) {
  const Calibration c = ParseCalibration("\xEF\xBB\xBF" + std::string(kCalib), "c.txt");
  EXPECT_TRUE(c.has_P[0]);
  EXPECT_DOUBLE_EQ(c.P2()(0, 0), 721.5377);
}

TEST(Calibration, FormatThenParseRoundTrips) {
  const Calibration c = ParseCalibration(kCalib, "c.txt");
  const Calibration back = ParseCalibration(FormatCalibration(c), "c2.txt");
  EXPECT_TRUE(back.P2().isApprox(c.P2(), 1e-12));
  EXPECT_TRUE(back.R0_rect.isApprox(c.R0_rect, 1e-12));
  EXPECT_TRUE(back.Tr_imu_to_velo.isApprox(c.Tr_imu_to_velo, 1e-12));
}

TEST(Calibration, ReadsTheFourRealRecordingDays) {
  MONOLSS_REQUIRE_SHARED();
  const std::string dir = testing::SharedDir() + "/kitti/training/calib/";
  // 000000 is 2011_09_28 (fx 707.0493), 000001 is 2011_09_26 (fx 721.5377).
  EXPECT_DOUBLE_EQ(ReadCalibrationFile(dir + "000000.txt").P2()(0, 0), 707.0493);
  EXPECT_DOUBLE_EQ(ReadCalibrationFile(dir + "000001.txt").P2()(0, 0), 721.5377);
  const Calibration c = ReadCalibrationFile(dir + "000000.txt");
  EXPECT_TRUE(c.has_P[0] && c.has_P[3] && c.has_R0_rect && c.has_Tr_imu_to_velo);
}

}  // namespace
}  // namespace monolss
