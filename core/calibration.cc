#include "monolss/core/calibration.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

namespace monolss {
namespace {

// Reads a 3x4 matrix from 12 values, or from 16 values whose last row is 0 0 0 1.
Eigen::Matrix<double, 3, 4> ToMatrix3x4(const std::vector<double>& v, const TextLocation& where,
                                        const std::string& key) {
  if (v.size() != 12 && v.size() != 16) {
    ThrowLineError(where, key + ": expected 12 values (3x4) or 16 (4x4), found " +
                              std::to_string(v.size()));
  }
  if (v.size() == 16 && !(v[12] == 0 && v[13] == 0 && v[14] == 0 && v[15] == 1)) {
    ThrowLineError(where, key + ": the last row of a 4x4 matrix must be 0 0 0 1");
  }
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[r * 4 + c];
  return m;
}

// R0_rect: 9 values (3x3), or 12/16 whose extra column is zero.
Eigen::Matrix3d ToRotation(const std::vector<double>& v, const TextLocation& where,
                           const std::string& key) {
  if (v.size() == 9) {
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = v[r * 3 + c];
    return m;
  }
  if (v.size() != 12 && v.size() != 16) {
    ThrowLineError(where, key + ": expected 9 values (3x3), 12 (3x4) or 16 (4x4), found " +
                              std::to_string(v.size()));
  }
  const Eigen::Matrix<double, 3, 4> m = ToMatrix3x4(v, where, key);
  if (m.col(3).cwiseAbs().maxCoeff() != 0) {
    ThrowLineError(where, key + ": a rectifying rotation has no translation column");
  }
  return m.leftCols<3>();
}

std::string FormatValues(const double* values, int count) {
  std::string out;
  char buffer[32];
  for (int i = 0; i < count; ++i) {
    std::snprintf(buffer, sizeof(buffer), i == 0 ? "%.12e" : " %.12e", values[i]);
    out += buffer;
  }
  return out;
}

std::string FormatMatrix3x4(const std::string& key, const Eigen::Matrix<double, 3, 4>& m) {
  double v[12];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) v[r * 4 + c] = m(r, c);
  return key + ": " + FormatValues(v, 12) + "\n";
}

// P2 must be a pinhole camera in KITTI's form K [I | t] = [fx s cx tx; 0 fy cy ty; 0 0 1 tz],
// which the detector, the refiner and the evaluator all assume, with a plausible focal length.
void CheckCameraMatrix(const Eigen::Matrix<double, 3, 4>& P, const TextLocation& where, const std::string& key) {
  const double fx = P(0, 0), fy = P(1, 1);
  if (!(fx > 0) || !(fy > 0)) {
    ThrowLineError(where, key + ": focal lengths fx = " + std::to_string(fx) + ", fy = " + std::to_string(fy) +
                              " must be positive");
  }
  constexpr double kMinFocal = 10, kMaxFocal = 1e5;  // pixels; KITTI's is ~721
  if (fx < kMinFocal || fy < kMinFocal || fx > kMaxFocal || fy > kMaxFocal) {
    ThrowLineError(where, key + ": focal lengths fx = " + std::to_string(fx) + ", fy = " + std::to_string(fy) +
                              " are implausible (expected 10..100000 pixels)");
  }
  if (fx > 4 * fy || fy > 4 * fx) {
    ThrowLineError(where, key + ": fx = " + std::to_string(fx) + " and fy = " + std::to_string(fy) +
                              " differ by more than 4x; pixels that far from square are a wrong matrix");
  }
  if (P(1, 0) != 0 || P(2, 0) != 0 || P(2, 1) != 0 || P(2, 2) != 1) {
    ThrowLineError(where, key + ": expected a camera matrix [fx s cx tx; 0 fy cy ty; 0 0 1 tz] (KITTI's form)");
  }
  if (std::abs(P(0, 2)) > kMaxFocal || std::abs(P(1, 2)) > kMaxFocal) {
    ThrowLineError(where, key + ": the principal point (" + std::to_string(P(0, 2)) + ", " + std::to_string(P(1, 2)) +
                              ") is implausible");
  }
}

}  // namespace

Eigen::Vector3d Calibration::VeloToRect(const Eigen::Vector3d& X) const {
  return R0_rect * (Tr_velo_to_cam.leftCols<3>() * X + Tr_velo_to_cam.col(3));
}

Calibration ParseCalibration(std::string_view text, const std::string& source) {
  Calibration calib;
  const std::vector<std::string_view> lines = SplitLines(text);
  for (size_t n = 0; n < lines.size(); ++n) {
    if (IsBlank(lines[n])) continue;
    const TextLocation where{source, static_cast<int>(n + 1)};
    const size_t colon = lines[n].find(':');
    if (colon == std::string_view::npos) ThrowLineError(where, "expected 'KEY: values'");
    const std::vector<std::string_view> key_fields = SplitFields(lines[n].substr(0, colon));
    if (key_fields.size() != 1) ThrowLineError(where, "expected 'KEY: values'");
    const std::string key(key_fields[0]);

    bool* seen = nullptr;
    int p_index = -1;
    if (key.size() == 2 && key[0] == 'P' && key[1] >= '0' && key[1] <= '3') {
      p_index = key[1] - '0';
      seen = &calib.has_P[p_index];
    } else if (key == "R0_rect" || key == "R_rect") {
      seen = &calib.has_R0_rect;
    } else if (key == "Tr_velo_to_cam" || key == "Tr_velo_cam") {
      seen = &calib.has_Tr_velo_to_cam;
    } else if (key == "Tr_imu_to_velo" || key == "Tr_imu_velo") {
      seen = &calib.has_Tr_imu_to_velo;
    } else {
      continue;  // other keys (e.g. from raw-data calibs) are not used
    }
    if (*seen) ThrowLineError(where, key + " appears twice");

    std::vector<double> values;
    for (std::string_view field : SplitFields(lines[n].substr(colon + 1))) {
      values.push_back(
          ParseFiniteDouble(field, where, key + " value " + std::to_string(values.size() + 1)));
    }
    if (p_index >= 0) {
      calib.P[p_index] = ToMatrix3x4(values, where, key);
      if (p_index == 2) CheckCameraMatrix(calib.P[2], where, key);
    } else if (seen == &calib.has_R0_rect) {
      calib.R0_rect = ToRotation(values, where, key);
    } else if (seen == &calib.has_Tr_velo_to_cam) {
      calib.Tr_velo_to_cam = ToMatrix3x4(values, where, key);
    } else {
      calib.Tr_imu_to_velo = ToMatrix3x4(values, where, key);
    }
    *seen = true;
  }
  if (!calib.has_P[2]) ThrowLineError(TextLocation{source, 0}, "no P2 entry");
  return calib;
}

Calibration ReadCalibrationFile(const std::string& path) {
  return ParseCalibration(ReadTextFile(path, size_t{1} << 20), path);  // a calibration is ~1 kB
}

Calibration CalibrationFromP2(const ProjectionMatrix& P2, const std::string& source) {
  const TextLocation where{source, 0};
  for (int i = 0; i < 12; ++i) {
    if (!std::isfinite(P2(i / 4, i % 4))) {
      ThrowLineError(where, "P2: value " + std::to_string(i + 1) + " is not finite");
    }
  }
  CheckCameraMatrix(P2, where, "P2");
  Calibration calib;
  calib.P[2] = P2;
  calib.has_P[2] = true;
  return calib;
}

std::string FormatCalibration(const Calibration& calib) {
  std::string out;
  for (int i = 0; i < 4; ++i) out += FormatMatrix3x4("P" + std::to_string(i), calib.P[i]);
  double r[9];
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 3; ++c) r[row * 3 + c] = calib.R0_rect(row, c);
  out += "R0_rect: " + FormatValues(r, 9) + "\n";
  out += FormatMatrix3x4("Tr_velo_to_cam", calib.Tr_velo_to_cam);
  out += FormatMatrix3x4("Tr_imu_to_velo", calib.Tr_imu_to_velo);
  return out;
}

void WriteCalibrationFile(const std::string& path, const Calibration& calib) {
  WriteFileAtomically(path, FormatCalibration(calib));
}

}  // namespace monolss
