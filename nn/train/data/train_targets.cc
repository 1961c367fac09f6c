#include "monolss/nn/train/data/train_targets.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace monolss::train {
namespace {

constexpr double kPi = 3.14159265358979323846;  // np.pi

int ClassId(const std::string& type) {
  if (type == "Pedestrian") return 0;
  if (type == "Car") return 1;
  if (type == "Cyclist") return 2;
  return -1;
}

// Object3d.get_obj_level() != 'UnKnown', with the label's box read as float32.
bool HasKnownLevel(const KittiObject& o) {
  if (o.truncated == -1) return true;  // 'DontCare' level
  const double height = static_cast<double>(static_cast<float>(o.box.y2)) -
                        static_cast<double>(static_cast<float>(o.box.y1)) + 1;
  if (height >= 40 && o.truncated <= 0.15 && o.occluded <= 0) return true;
  if (height >= 25 && o.truncated <= 0.3 && o.occluded <= 1) return true;
  return height >= 25 && o.truncated <= 0.5 && o.occluded <= 2;
}

// kitti_utils.affine_transform: the point is rounded to float32, the product is double.
std::array<double, 2> Affine(const std::array<double, 6>& t, double x, double y) {
  const double xf = static_cast<float>(x), yf = static_cast<float>(y);
  return {t[0] * xf + t[1] * yf + t[2], t[3] * xf + t[4] * yf + t[5]};
}

double WrapOnce(double a) {
  if (a > kPi) a -= 2 * kPi;
  if (a < -kPi) a += 2 * kPi;
  return a;
}

double PyMod(double a, double m) {  // Python's float %: the result has the sign of m
  double r = std::fmod(a, m);
  if (r != 0 && (r < 0) != (m < 0)) r += m;
  return r;
}

}  // namespace

int FrameTargets::NumObjects() const {
  return static_cast<int>(std::count(mask_2d.begin(), mask_2d.end(), uint8_t{1}));
}

FrameTargets EmptyTargets(const TargetOptions& o) {
  FrameTargets t;
  t.width = o.out_width;
  t.height = o.out_height;
  t.max_objects = o.max_objects;
  const size_t n = o.max_objects;
  t.heatmap.assign(static_cast<size_t>(kNumClasses) * o.out_width * o.out_height, 0.0f);
  t.depth.assign(n, 0);
  t.heading_res.assign(n, 0);
  t.size_2d.assign(n, {0, 0});
  t.offset_2d.assign(n, {0, 0});
  t.offset_3d.assign(n, {0, 0});
  t.size_3d.assign(n, {0, 0, 0});
  t.indices.assign(n, 0);
  t.heading_bin.assign(n, 0);
  t.cls_ids.assign(n, 0);
  t.mask_2d.assign(n, 0);
  return t;
}

void AngleToClass(double angle, int64_t* bin, double* residual) {
  const double per_class = 2 * kPi / kHeadingBins;
  angle = PyMod(angle, 2 * kPi);
  const double shifted = PyMod(angle + per_class / 2, 2 * kPi);
  *bin = static_cast<int64_t>(shifted / per_class);
  *residual = shifted - (*bin * per_class + per_class / 2);
}

double GaussianRadius(float width, float height) {
  // numpy 1.x: float32 scalar sums and products stay float32; mixing in a Python float gives
  // float64.
  const double overlap = 0.7;
  const double sum = static_cast<float>(height + width);
  const double product = static_cast<float>(width * height);
  const double b1 = sum, c1 = product * (1 - overlap) / (1 + overlap);
  const double r1 = (b1 + std::sqrt(b1 * b1 - 4 * c1)) / 2;
  const double b2 = 2 * sum, c2 = (1 - overlap) * width * height;
  const double r2 = (b2 + std::sqrt(b2 * b2 - 4 * 4 * c2)) / 2;
  const double a3 = 4 * overlap, b3 = -2 * overlap * sum, c3 = (overlap - 1) * width * height;
  const double r3 = (b3 + std::sqrt(b3 * b3 - 4 * a3 * c3)) / 2;
  return std::min({r1, r2, r3});
}

void DrawGaussian(float* plane, int width, int height, int x, int y, int radius) {
  const int diameter = 2 * radius + 1;
  const double sigma = diameter / 6.0, m = (diameter - 1) / 2.0;
  const int left = std::min(x, radius), right = std::min(width - x, radius + 1);
  const int top = std::min(y, radius), bottom = std::min(height - y, radius + 1);
  if (left + right <= 0 || top + bottom <= 0) return;
  const double eps = std::numeric_limits<double>::epsilon();  // h.max() is 1 (the centre)
  for (int dy = -top; dy < bottom; ++dy) {
    for (int dx = -left; dx < right; ++dx) {
      const double gx = -m + (dx + radius), gy = -m + (dy + radius);
      double g = std::exp(-(gx * gx + gy * gy) / (2 * sigma * sigma));
      if (g < eps) g = 0;
      float& cell = plane[static_cast<size_t>(y + dy) * width + (x + dx)];
      cell = std::max(cell, static_cast<float>(g));
    }
  }
}

int EncodeObjects(const std::vector<KittiObject>& objects, int first_slot, int count,
                  const ProjectionMatrix& p2d, const std::array<double, 6>& affine,
                  const TargetOptions& o, FrameTargets* t) {
  // The official Calibration holds P2 as float32.
  Eigen::Matrix<double, 3, 4> p2;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) p2(r, c) = static_cast<float>(p2d(r, c));
  const double cu = p2(0, 2), fu = p2(0, 0);
  const float ds = static_cast<float>(o.downsample);
  int encoded = 0;
  count = std::min<int>(count, static_cast<int>(objects.size()));
  for (int i = 0; i < count; ++i) {
    const KittiObject& obj = objects[i];
    const int cls = ClassId(obj.type);
    const bool merged = o.class_merging && (obj.type == "Van" || obj.type == "Truck");
    if (cls < 0 && !merged) continue;  // not in the writelist
    const float pos_x = static_cast<float>(obj.box3d.x), pos_y = static_cast<float>(obj.box3d.y);
    const float pos_z = static_cast<float>(obj.box3d.z);
    if (!HasKnownLevel(obj) || pos_z < 2) continue;

    const float bx1 = static_cast<float>(obj.box.x1), by1 = static_cast<float>(obj.box.y1);
    const float bx2 = static_cast<float>(obj.box.x2), by2 = static_cast<float>(obj.box.y2);
    const std::array<double, 2> p1 = Affine(affine, bx1, by1), p2b = Affine(affine, bx2, by2);
    const float box[4] = {static_cast<float>(p1[0]) / ds, static_cast<float>(p1[1]) / ds,
                          static_cast<float>(p2b[0]) / ds, static_cast<float>(p2b[1]) / ds};
    const float centre_2d[2] = {static_cast<float>(static_cast<float>(box[0] + box[2]) / 2.0),
                                static_cast<float>(static_cast<float>(box[1] + box[3]) / 2.0)};

    // rect_to_img divides by the point's z (not by the third projected coordinate).
    const double X = pos_x, Y = pos_y - obj.box3d.h / 2, Z = pos_z;
    const double u = (p2(0, 0) * X + p2(0, 1) * Y + p2(0, 2) * Z + p2(0, 3)) / Z;
    const double v = (p2(1, 0) * X + p2(1, 1) * Y + p2(1, 2) * Z + p2(1, 3)) / Z;
    std::array<double, 2> centre_3d = Affine(affine, u, v);
    centre_3d[0] /= o.downsample;
    centre_3d[1] /= o.downsample;
    const int cx = static_cast<int>(centre_3d[0]), cy = static_cast<int>(centre_3d[1]);  // trunc
    if (cx < 0 || cx >= o.out_width || cy < 0 || cy >= o.out_height) continue;

    const float w = box[2] - box[0], h = box[3] - box[1];
    const int radius = std::max(0, static_cast<int>(GaussianRadius(w, h)));
    const size_t plane = static_cast<size_t>(o.out_width) * o.out_height;
    if (merged) {
      DrawGaussian(t->heatmap.data() + 1 * plane, o.out_width, o.out_height, cx, cy, radius);
      continue;
    }
    const int slot = first_slot + i;
    DrawGaussian(t->heatmap.data() + cls * plane, o.out_width, o.out_height, cx, cy, radius);
    t->cls_ids[slot] = cls;
    t->indices[slot] = static_cast<int64_t>(cy) * o.out_width + cx;
    t->offset_2d[slot] = {centre_2d[0] - cx, centre_2d[1] - cy};
    t->size_2d[slot] = {w, h};
    t->depth[slot] = pos_z;

    const double u_box = static_cast<float>(bx1 + bx2) / 2.0;
    const double alpha = WrapOnce(WrapOnce(obj.box3d.ry - std::atan2(u_box - cu, fu)));
    double residual = 0;
    AngleToClass(alpha, &t->heading_bin[slot], &residual);
    t->heading_res[slot] = static_cast<float>(residual);

    t->offset_3d[slot] = {static_cast<float>(centre_3d[0] - cx), static_cast<float>(centre_3d[1] - cy)};
    const float dims[3] = {static_cast<float>(obj.box3d.h), static_cast<float>(obj.box3d.w),
                           static_cast<float>(obj.box3d.l)};
    for (int k = 0; k < 3; ++k) {
      t->size_3d[slot][k] = static_cast<float>(dims[k] - o.class_mean_sizes[cls][k]);
    }
    if (obj.truncated <= 0.5 && obj.occluded <= 2) t->mask_2d[slot] = 1;
    ++encoded;
  }
  return encoded;
}

}  // namespace monolss::train
