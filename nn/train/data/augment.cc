#include "monolss/nn/train/data/augment.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "monolss/core/error.h"

namespace monolss::train {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) {
  if (a > kPi) a -= 2 * kPi;
  if (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

std::string AugmentOptions::Validate() const {
  for (double p : {flip, crop, mixup}) {
    if (!(p >= 0 && p <= 1)) return "augmentation probabilities must be in [0, 1]";
  }
  if (!(scale >= 0 && scale < 1) || !(shift >= 0 && shift < 0.5)) return "crop scale must be in [0, 1), shift in [0, 0.5)";
  if (flip_camera != "exact" && flip_camera != "official") return "flip camera must be exact or official";
  if (!(beta_alpha >= 0)) return "the MixUp3D Beta alpha must be >= 0";
  return "";
}

AugmentDraw DrawAugmentation(const AugmentOptions& o, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0, 1);
  std::normal_distribution<double> normal(0, 1);
  AugmentDraw d;
  d.mix = uniform(rng) < o.mixup;
  d.flip = uniform(rng) < o.flip;
  d.crop = uniform(rng) < o.crop;
  if (d.crop) {
    d.crop_factor = std::clamp(normal(rng) * o.scale + 1, 1 - o.scale, 1 + o.scale);
    d.shift_x = std::clamp(normal(rng) * o.shift, -2 * o.shift, 2 * o.shift);
    d.shift_y = std::clamp(normal(rng) * o.shift, -2 * o.shift, 2 * o.shift);
  }
  if (d.mix && o.beta_alpha > 0) {
    std::gamma_distribution<double> gamma(o.beta_alpha, 1.0);
    const double a = gamma(rng), b = gamma(rng);
    d.lambda = a + b > 0 ? b / (a + b) : 0.5;
  }
  return d;
}

ProjectionMatrix FlipCameraExact(const ProjectionMatrix& p, int width) {
  // u' = (W - 1) - u for every point mirrored in x: the principal point and the x translation
  // (with the z offset P2[2,3]) change, the focal lengths do not.
  ProjectionMatrix f = p;
  const double w = width - 1;
  f(0, 2) = w * p(2, 2) - p(0, 2);
  f(0, 3) = w * p(2, 3) - p(0, 3);
  f(0, 1) = -p(0, 1);
  return f;
}

ProjectionMatrix FlipCameraOfficial(const ProjectionMatrix& p, int width, int height) {
  // Calibration.flip: 8 points on a 4 x 2 image grid at depths 2..78 m, back-projected, mirrored
  // (X -> -X, u -> W - u), and a pinhole with fu = fv refitted by SVD in double precision.
  const double cu = p(0, 2), cv = p(1, 2), fu = p(0, 0), fv = p(1, 1);
  const double tx = p(0, 3) / -fu, ty = p(1, 3) / -fv;
  Eigen::Matrix<double, 16, 7> a = Eigen::Matrix<double, 16, 7>::Zero();
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) {
      const int i = r * 4 + c;
      const double u = width * c / 3.0, v = static_cast<double>(height) * r, d = 2 + 76.0 * i / 7;
      const double x = -(((u - cu) * d) / fu + tx), y = ((v - cv) * d) / fv + ty, z = d;
      const double uf = width - u;
      a.row(2 * i) << x, z, 0, 1, 0, -uf, -uf * z;
      a.row(2 * i + 1) << y, 0, z, 0, 1, -v, -v * z;
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  Eigen::VectorXd n = svd.matrixV().col(6);
  n /= n(6);
  ProjectionMatrix f = ProjectionMatrix::Zero();
  f(0, 0) = f(1, 1) = n(0);
  f(0, 2) = n(1);
  f(1, 2) = n(2);
  f(0, 3) = n(3);
  f(1, 3) = n(4);
  f(2, 3) = p(2, 3);
  f(2, 2) = 0;  // as the official matrix; its projection divides by the point's z anyway
  return f;
}

void FlipObjects(std::vector<KittiObject>* objects, int width, bool exact) {
  const double w = exact ? width - 1 : width;
  for (KittiObject& o : *objects) {
    const double x1 = o.box.x1, x2 = o.box.x2;
    o.box.x1 = w - x2;
    o.box.x2 = w - x1;
    if (o.type == "DontCare") continue;
    o.box3d.ry = Wrap(kPi - o.box3d.ry);
    o.box3d.x = -o.box3d.x;
    if (o.alpha != -10) o.alpha = Wrap(kPi - o.alpha);
  }
}

cv::Mat BlendLikePil(const cv::Mat& a, const cv::Mat& b, double alpha) {
  if (a.size() != b.size() || a.type() != CV_8UC3 || b.type() != CV_8UC3) {
    throw Error("blend: the images differ in size or type");
  }
  cv::Mat out(a.size(), CV_8UC3);
  const float al = static_cast<float>(alpha);
  for (int y = 0; y < a.rows; ++y) {
    const uchar* pa = a.ptr<uchar>(y);
    const uchar* pb = b.ptr<uchar>(y);
    uchar* po = out.ptr<uchar>(y);
    for (int x = 0; x < a.cols * 3; ++x) {
      const float t = static_cast<float>(pa[x]) + al * static_cast<float>(static_cast<int>(pb[x]) - pa[x]);
      po[x] = t <= 0 ? 0 : t >= 255 ? 255 : static_cast<uchar>(t);
    }
  }
  return out;
}

}  // namespace monolss::train
