#include "monolss/core/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <yaml-cpp/yaml.h>

#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"
#include "monolss/core/yaml_keys.h"

namespace monolss {
namespace {

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", v);
  return buffer;
}

// yaml-cpp's line is 0-based.
TextLocation Where(const std::string& source, const YAML::Node& node) {
  return {source, node.Mark().is_null() ? 0 : node.Mark().line + 1};
}

double ScalarValue(const YAML::Node& node, const std::string& source, const std::string& field) {
  if (!node.IsScalar()) ThrowLineError(Where(source, node), field + ": expected a number");
  return ParseFiniteDouble(node.Scalar(), Where(source, node), field);
}

// OpenCV's `!!opencv-matrix {rows, cols, dt, data}` and ROS's `{rows, cols, data}`, or a plain
// list of numbers.
std::vector<double> MatrixValues(const YAML::Node& node, const std::string& source, const std::string& field) {
  const YAML::Node data = node.IsMap() ? node["data"] : node;
  if (!data || !data.IsSequence()) ThrowLineError(Where(source, node), field + ": expected a matrix with 'data: [...]'");
  std::vector<double> values;
  for (size_t i = 0; i < data.size(); ++i) {
    values.push_back(ScalarValue(data[i], source, field + " value " + std::to_string(i + 1)));
  }
  if (node.IsMap() && node["rows"] && node["cols"]) {
    const double rows = ScalarValue(node["rows"], source, field + " rows");
    const double cols = ScalarValue(node["cols"], source, field + " cols");
    if (rows * cols != static_cast<double>(values.size())) {
      ThrowLineError(Where(source, node), field + ": rows x cols = " + Number(rows) + " x " + Number(cols) +
                                              " but data holds " + std::to_string(values.size()) + " values");
    }
  }
  return values;
}

int ImageSide(const YAML::Node& node, const std::string& source, const std::string& field) {
  const double v = ScalarValue(node, source, field);
  if (v != std::floor(v) || v < 1 || v > 100000) {
    ThrowFieldError(Where(source, node), field, node.Scalar(), "must be a whole number of pixels, 1..100000");
  }
  return static_cast<int>(v);
}

bool IsAllowedDistortionCount(size_t n) { return n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14; }

}  // namespace

bool Camera::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0) return true;
  }
  return false;
}

ProjectionMatrix Camera::P2() const {
  ProjectionMatrix P = ProjectionMatrix::Zero();
  P(0, 0) = fx;
  P(0, 2) = cx;
  P(1, 1) = fy;
  P(1, 2) = cy;
  P(2, 2) = 1;
  P.col(3) = p2_offset;
  return P;
}

std::string Camera::Problem(int image_width, int image_height) const {
  for (double v : {fx, fy, cx, cy}) {
    if (!std::isfinite(v)) return "the intrinsics must be finite numbers";
  }
  if (!(fx > 0) || !(fy > 0)) return "focal lengths fx = " + Number(fx) + ", fy = " + Number(fy) + " must be positive";
  if (fx < 10 || fy < 10 || fx > 1e5 || fy > 1e5) {
    return "focal lengths fx = " + Number(fx) + ", fy = " + Number(fy) + " are implausible (expected 10..100000 pixels)";
  }
  if (fx > 4 * fy || fy > 4 * fx) return "fx = " + Number(fx) + " and fy = " + Number(fy) + " differ by more than 4x";
  if (width > 0 && (width != image_width || height != image_height)) {
    return "calibrated for " + std::to_string(width) + "x" + std::to_string(height) + " images, but the image is " +
           std::to_string(image_width) + "x" + std::to_string(image_height) +
           " (intrinsics do not carry over to another resolution or crop)";
  }
  // A crop may move the principal point out of the image, but not by more than the image's size.
  if (!(cx >= -image_width && cx <= 2.0 * image_width && cy >= -image_height && cy <= 2.0 * image_height)) {
    return "the principal point (" + Number(cx) + ", " + Number(cy) + ") lies far outside the " +
           std::to_string(image_width) + "x" + std::to_string(image_height) +
           " image (expected within the image, or at most its own size beyond its edges)";
  }
  if (!IsAllowedDistortionCount(distortion.size())) {
    return std::to_string(distortion.size()) + " distortion coefficients (OpenCV's model takes 4, 5, 8, 12 or 14)";
  }
  for (double d : distortion) {
    if (!std::isfinite(d)) return "the distortion coefficients must be finite";
  }
  if (!p2_offset.allFinite()) return "P2's 4th column must be finite";
  return "";
}

void Camera::CheckFor(int image_width, int image_height, const std::string& source) const {
  if (const std::string problem = Problem(image_width, image_height); !problem.empty()) {
    throw Error(source + ": " + problem);
  }
}

Camera CameraFromCalibration(const Calibration& calib, const std::string& source) {
  const ProjectionMatrix& P = calib.P2();
  if (std::abs(P(0, 1)) > 1e-9 * std::abs(P(0, 0))) {
    char skew[32];
    std::snprintf(skew, sizeof(skew), "%.6g", P(0, 1));
    throw Error(source + ": P2 has a skew of " + skew +
                " px, which the detector cannot honour (it assumes perpendicular pixel axes, skew 0)");
  }
  Camera camera;
  camera.fx = P(0, 0);
  camera.fy = P(1, 1);
  camera.cx = P(0, 2);
  camera.cy = P(1, 2);
  camera.p2_offset = P.col(3);
  return camera;
}

Calibration CalibrationFromCamera(const Camera& camera) {
  Calibration calib;
  for (int i = 0; i < 4; ++i) {
    calib.P[i] = camera.P2();
    calib.has_P[i] = true;
  }
  return calib;
}

std::optional<Camera> CameraFromMatrix(const std::array<double, 9>& k) {
  if (k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1) return std::nullopt;
  Camera camera;
  camera.fx = k[0], camera.cx = k[2], camera.fy = k[4], camera.cy = k[5];
  return camera;
}

Camera ParseIntrinsics(const std::string& text, const std::string& option) {
  std::string spaced = text;
  for (char& c : spaced) {
    if (c == ',') c = ' ';
  }
  const std::vector<std::string_view> fields = SplitFields(spaced);
  const TextLocation where{option, 0};
  if (fields.size() != 4) {
    throw Error(option + " '" + text + "': expected fx,fy,cx,cy (4 numbers, pixels), found " +
                std::to_string(fields.size()));
  }
  static const char* kNames[4] = {"fx", "fy", "cx", "cy"};
  double v[4];
  for (int i = 0; i < 4; ++i) {
    try {
      v[i] = ParseFiniteDouble(fields[i], where, kNames[i]);
    } catch (const Error&) {
      throw Error(option + ": " + kNames[i] + " '" + std::string(fields[i]) + "' is not a finite number");
    }
  }
  Camera camera;
  camera.fx = v[0], camera.fy = v[1], camera.cx = v[2], camera.cy = v[3];
  return camera;
}

namespace {
constexpr size_t kMaxCameraFileBytes = 1 << 20;  // a camera YAML or calibration is ~1 kB
}  // namespace

Camera ParseCameraYaml(const std::string& text, const std::string& source) {
  // OpenCV writes a "%YAML:1.0" directive, which is not YAML 1.2; the rest is plain YAML.
  std::string yaml = text;
  if (yaml.rfind("%YAML:", 0) == 0) yaml.replace(0, yaml.find('\n'), "");
  CheckYamlKeysUnique(yaml, source);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    ThrowLineError({source, e.mark.is_null() ? 0 : e.mark.line + 1}, "not a camera YAML: " + e.msg);
  }
  if (!root.IsMap()) ThrowLineError({source, 0}, "not a camera YAML (expected keys camera_matrix, ...)");
  const YAML::Node matrix = root["camera_matrix"] ? root["camera_matrix"] : root["K"];
  if (!matrix) ThrowLineError({source, 0}, "no camera_matrix (or K) entry");
  const std::vector<double> k = MatrixValues(matrix, source, "camera_matrix");
  if (k.size() != 9) {
    ThrowLineError(Where(source, matrix), "camera_matrix: expected 9 values (3x3), found " + std::to_string(k.size()));
  }
  std::array<double, 9> values;
  std::copy(k.begin(), k.end(), values.begin());
  std::optional<Camera> pinhole = CameraFromMatrix(values);
  if (!pinhole) ThrowLineError(Where(source, matrix), "camera_matrix: expected [fx 0 cx; 0 fy cy; 0 0 1]");
  Camera camera = *pinhole;
  if (const YAML::Node model = root["distortion_model"]) {
    const std::string name = model.IsScalar() ? model.Scalar() : "";
    if (name != "plumb_bob" && name != "rational_polynomial" && name != "none" && !name.empty()) {
      ThrowFieldError(Where(source, model), "distortion_model", name,
                      "is not supported (plumb_bob and rational_polynomial are; fisheye lenses are not)");
    }
  }
  const YAML::Node dist = root["distortion_coefficients"] ? root["distortion_coefficients"] : root["D"];
  if (dist) {
    camera.distortion = MatrixValues(dist, source, "distortion_coefficients");
    if (!IsAllowedDistortionCount(camera.distortion.size())) {
      ThrowLineError(Where(source, dist), "distortion_coefficients: " + std::to_string(camera.distortion.size()) +
                                              " values (OpenCV's model takes 4, 5, 8, 12 or 14)");
    }
  }
  const YAML::Node w = root["image_width"], h = root["image_height"];
  if (static_cast<bool>(w) != static_cast<bool>(h)) {
    ThrowLineError({source, 0}, "give both image_width and image_height, or neither");
  }
  if (w) {
    camera.width = ImageSide(w, source, "image_width");
    camera.height = ImageSide(h, source, "image_height");
  }
  if (const std::string problem = camera.Problem(camera.width > 0 ? camera.width : 100000,
                                                 camera.height > 0 ? camera.height : 100000);
      !problem.empty()) {
    ThrowLineError(Where(source, matrix), "camera_matrix: " + problem);
  }
  return camera;
}

Camera ReadCameraFile(const std::string& path) {
  const std::string text = ReadTextFile(path, kMaxCameraFileBytes);
  // A KITTI calibration: a line that starts with "P2:".
  const std::vector<std::string_view> lines = SplitLines(text);
  for (std::string_view line : lines) {
    if (line.rfind("P2:", 0) == 0) return CameraFromCalibration(ParseCalibration(text, path), path);
  }
  return ParseCameraYaml(text, path);
}

}  // namespace monolss
