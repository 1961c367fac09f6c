#include "monolss/geometry/object_priors.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "monolss/core/box3d.h"
#include "monolss/core/calibration.h"
#include "monolss/core/kitti_label.h"
#include "monolss/core/kitti_root.h"

namespace monolss::geometry {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

// 1.4826 x median absolute deviation: a standard deviation that ignores outliers.
double RobustStd(const std::vector<double>& values) {
  const double median = Median(values);
  std::vector<double> deviations;
  for (double v : values) deviations.push_back(std::abs(v - median));
  return 1.4826 * Median(deviations);
}

struct BottomPoint {
  double x, y, z;
};

// Least squares y = a + b x + c z.
GroundPlane FitPlane(const std::vector<BottomPoint>& points) {
  Eigen::MatrixXd A(points.size(), 3);
  Eigen::VectorXd y(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    A.row(i) << 1, points[i].x, points[i].z;
    y(i) = points[i].y;
  }
  const Eigen::Vector3d p = A.colPivHouseholderQr().solve(y);
  return {p(0), p(1), p(2)};
}

// Objects whose bottom centre is a good sample of the ground: clearly visible Cars.
bool IsGroundSample(const KittiObject& o) {
  return o.type == "Car" && o.truncated <= 0.3 && o.occluded <= 1 && o.box3d.z > 2 &&
         o.box3d.z < 60;
}

}  // namespace

const DimensionPrior* ObjectPriors::Dimensions(const std::string& type) const {
  const auto it = dimensions.find(type);
  return it == dimensions.end() ? nullptr : &it->second;
}

ObjectPriors ObjectPriors::KittiTrainDefaults() {
  // MeasureObjectPriors(shared KITTI root, ImageSets/train.txt); a test recomputes them.
  ObjectPriors p;
  auto dims = [&](const char* type, double mh, double mw, double ml, double sh, double sw,
                  double sl, int count) {
    DimensionPrior d;
    d.mean_log[0] = mh, d.mean_log[1] = mw, d.mean_log[2] = ml;
    d.std_log[0] = sh, d.std_log[1] = sw, d.std_log[2] = sl;
    d.count = count;
    p.dimensions[type] = d;
  };
#include "monolss/geometry/kitti_train_priors.inc"
  return p;
}

ObjectPriors MeasureObjectPriors(const std::string& kitti_root, const std::vector<std::string>& ids) {
  const KittiRoot root(kitti_root);
  std::map<std::string, std::vector<Eigen::Vector3d>> log_dims;
  std::vector<double> height_ratios, width_ratios;
  std::vector<BottomPoint> all_points;
  std::vector<std::vector<BottomPoint>> frame_points;
  for (const std::string& id : ids) {
    const Calibration calib = ReadCalibrationFile(root.CalibPath(id));
    std::vector<BottomPoint> points;
    for (const KittiObject& o : ReadLabelFile(root.LabelPath(id))) {
      if (o.type == "DontCare" || o.box3d.h <= 0 || o.box3d.w <= 0 || o.box3d.l <= 0) continue;
      log_dims[o.type].push_back(
          {std::log(o.box3d.h), std::log(o.box3d.w), std::log(o.box3d.l)});
      if (!IsGroundSample(o)) continue;
      points.push_back({o.box3d.x, o.box3d.y, o.box3d.z});
      if (o.truncated > 0 || o.occluded > 0) continue;
      // The unclipped extent of the projected corners (all in front of the camera here).
      const auto corners = BoxCorners(o.box3d);
      double u_min = 1e9, u_max = -1e9, v_min = 1e9, v_max = -1e9;
      for (int k = 0; k < 8; ++k) {
        const auto uv = ProjectPoint(calib.P2(), corners.col(k));
        if (!uv) continue;
        u_min = std::min(u_min, (*uv)(0)), u_max = std::max(u_max, (*uv)(0));
        v_min = std::min(v_min, (*uv)(1)), v_max = std::max(v_max, (*uv)(1));
      }
      const double box_h = o.box.y2 - o.box.y1, box_w = o.box.x2 - o.box.x1;
      if (box_h > 1 && box_w > 1) {
        height_ratios.push_back((v_max - v_min) / box_h);
        width_ratios.push_back((u_max - u_min) / box_w);
      }
    }
    all_points.insert(all_points.end(), points.begin(), points.end());
    frame_points.push_back(std::move(points));
  }

  ObjectPriors priors;
  for (const auto& [type, values] : log_dims) {
    DimensionPrior d;
    d.count = static_cast<int>(values.size());
    for (int j = 0; j < 3; ++j) {
      double sum = 0, sum2 = 0;
      for (const auto& v : values) sum += v(j), sum2 += v(j) * v(j);
      d.mean_log[j] = sum / d.count;
      d.std_log[j] = std::sqrt(std::max(0.0, sum2 / d.count - d.mean_log[j] * d.mean_log[j]));
    }
    priors.dimensions[type] = d;
  }
  priors.box_height_ratio = Median(height_ratios);
  priors.box_width_ratio = Median(width_ratios);
  if (all_points.size() >= 3) priors.ground_mean = FitPlane(all_points);
  // Per-frame planes where a frame has enough spread-out samples; their spread is the prior's.
  std::vector<double> as, bs, cs, residuals;
  for (const auto& points : frame_points) {
    if (points.size() < 4) continue;
    const GroundPlane plane = FitPlane(points);
    as.push_back(plane.a), bs.push_back(plane.b), cs.push_back(plane.c);
    for (const BottomPoint& q : points) residuals.push_back(q.y - plane.HeightAt(q.x, q.z));
  }
  priors.ground_std = {RobustStd(as), RobustStd(bs), RobustStd(cs)};
  priors.ground_residual = RobustStd(residuals);
  return priors;
}

}  // namespace monolss::geometry
