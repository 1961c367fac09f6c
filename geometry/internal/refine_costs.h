// The refiner's residuals as Ceres cost functors. One parameter block per object, so that a
// recording's problem has the Schur structure (objects eliminated, the plane left):
//   object[7] = bottom centre x, y, z (camera frame, y down), yaw ry, log h, log w, log l
// and one per frame (or recording): plane[3] = (a, b, c) of the ground y = a + b x + c z.
// Every residual is (value - expected) / sigma.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

namespace monolss::geometry {

// Indices into an object's parameter block.
enum ObjectParameter { kX = 0, kY, kZ, kYaw, kLogH, kLogW, kLogL, kObjectParameters };

// The 8 corners of a box from its parameters, as in core's BoxCorners.
template <typename T>
void BoxCornersFromParameters(const T* object, T corners[8][3]) {
  const T h = exp(object[kLogH]), w = exp(object[kLogW]), l = exp(object[kLogL]);
  const T c = cos(object[kYaw]), s = sin(object[kYaw]);
  const double xs[4] = {0.5, 0.5, -0.5, -0.5}, zs[4] = {0.5, -0.5, -0.5, 0.5};
  for (int k = 0; k < 8; ++k) {
    const T ox = l * xs[k % 4], oz = w * zs[k % 4];
    corners[k][0] = object[kX] + c * ox + s * oz;
    corners[k][1] = k < 4 ? object[kY] : object[kY] - h;
    corners[k][2] = object[kZ] - s * ox + c * oz;
  }
}

template <typename T>
void Project(const Eigen::Matrix<double, 3, 4>& P, const T* X, T* uv) {
  const T p0 = P(0, 0) * X[0] + P(0, 1) * X[1] + P(0, 2) * X[2] + P(0, 3);
  const T p1 = P(1, 0) * X[0] + P(1, 1) * X[1] + P(1, 2) * X[2] + P(1, 3);
  const T p2 = P(2, 0) * X[0] + P(2, 1) * X[1] + P(2, 2) * X[2] + P(2, 3);
  uv[0] = p0 / p2;
  uv[1] = p1 / p2;
}

// The extremes of the projected corners against the detected box's sides (x1, y1, x2, y2),
// each side with its own sigma; a side with sigma <= 0 is not used (its residual is 0).
struct Box2DResidual {
  Eigen::Matrix<double, 3, 4> P;
  std::array<double, 4> expected;  // x1, y1, x2, y2 the projected box should have
  std::array<double, 4> sigma;

  template <typename T>
  bool operator()(const T* object, T* residual) const {
    T corners[8][3];
    BoxCornersFromParameters(object, corners);
    T uv[2];
    Project(P, corners[0], uv);
    T u_min = uv[0], u_max = uv[0], v_min = uv[1], v_max = uv[1];
    for (int k = 1; k < 8; ++k) {
      Project(P, corners[k], uv);
      if (uv[0] < u_min) u_min = uv[0];
      if (uv[0] > u_max) u_max = uv[0];
      if (uv[1] < v_min) v_min = uv[1];
      if (uv[1] > v_max) v_max = uv[1];
    }
    const T sides[4] = {u_min, v_min, u_max, v_max};
    for (int i = 0; i < 4; ++i) {
      residual[i] = sigma[i] > 0 ? (sides[i] - expected[i]) / sigma[i] : T(0);
    }
    return true;
  }
};

// The projection of the box's 3D centre (the bottom centre raised by h/2) on a fixed pixel.
struct CentreResidual {
  Eigen::Matrix<double, 3, 4> P;
  double u = 0, v = 0, sigma = 1;

  template <typename T>
  bool operator()(const T* object, T* residual) const {
    const T centre[3] = {object[kX], object[kY] - 0.5 * exp(object[kLogH]), object[kZ]};
    T uv[2];
    Project(P, centre, uv);
    residual[0] = (uv[0] - u) / sigma;
    residual[1] = (uv[1] - v) / sigma;
    return true;
  }
};

// z against one Gaussian depth estimate.
struct DepthResidual {
  double depth = 0, sigma = 1;

  template <typename T>
  bool operator()(const T* object, T* residual) const {
    residual[0] = (object[kZ] - depth) / sigma;
    return true;
  }
};

// z against a mixture of Gaussians (MonoLSS's 49 samples weighted by their selection
// probabilities): r = sqrt(2 (nll(z) - min nll)), so that r^2 / 2 is the negative
// log-likelihood up to a constant, as Ceres' cost expects. Analytic derivative.
class DepthMixtureCost : public ceres::SizedCostFunction<1, kObjectParameters> {
 public:
  struct Component {
    double mean, sigma, weight;
  };
  // Weights need not sum to 1; components with weight <= 0 are dropped. At least one must remain.
  explicit DepthMixtureCost(std::vector<Component> components);

  double NegLogLikelihood(double z, double* first = nullptr, double* second = nullptr) const;
  double min_nll() const { return min_nll_; }
  double mode() const { return mode_; }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::vector<Component> components_;
  double min_nll_ = 0, mode_ = 0;
};

// Log dimensions around the detection's (sigma_detection) and the class mean (the class spread).
struct DimensionResidual {
  std::array<double, 3> detection_log;
  double detection_sigma = 0.05;
  std::array<double, 3> class_mean_log;
  std::array<double, 3> class_std_log;

  template <typename T>
  bool operator()(const T* object, T* residual) const {
    for (int j = 0; j < 3; ++j) {
      residual[j] = (object[kLogH + j] - detection_log[j]) / detection_sigma;
      residual[3 + j] = (object[kLogH + j] - class_mean_log[j]) / class_std_log[j];
    }
    return true;
  }
};

// Yaw around the detection's (the bounds keep it within a fraction of pi, so no wrapping).
struct YawResidual {
  double yaw = 0, sigma = 0.1;

  template <typename T>
  bool operator()(const T* object, T* residual) const {
    residual[0] = (object[kYaw] - yaw) / sigma;
    return true;
  }
};

// The bottom centre's height against the ground plane under it.
struct GroundContactResidual {
  double sigma = 0.25;

  template <typename T>
  bool operator()(const T* object, const T* plane, T* residual) const {
    residual[0] = (object[kY] - (plane[0] + plane[1] * object[kX] + plane[2] * object[kZ])) / sigma;
    return true;
  }
};

// The plane's prior: (a, b, c) around the training mean with the spread of per-frame planes.
struct GroundPriorResidual {
  std::array<double, 3> mean, sigma;

  template <typename T>
  bool operator()(const T* plane, T* residual) const {
    for (int j = 0; j < 3; ++j) residual[j] = (plane[j] - mean[j]) / sigma[j];
    return true;
  }
};

// Two objects in bird's-eye view: their centres must be at least the sum of their half-widths
// apart (the footprints' inscribed circles may not intersect: overlap for certain, whatever the
// yaws). Zero residual when they are apart, so it only acts on interpenetration.
struct OverlapResidual {
  double sigma = 0.1;

  template <typename T>
  bool operator()(const T* a, const T* b, T* residual) const {
    const T dx = a[kX] - b[kX], dz = a[kZ] - b[kZ];
    const T distance = sqrt(dx * dx + dz * dz + 1e-12);
    const T min_distance = 0.5 * (exp(a[kLogW]) + exp(b[kLogW]));
    residual[0] = distance < min_distance ? (min_distance - distance) / sigma : T(0);
    return true;
  }
};

}  // namespace monolss::geometry
