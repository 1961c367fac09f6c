#include "monolss/core/iou.h"

#include <algorithm>
#include <cmath>

namespace monolss {
namespace {

// Clipping a quadrilateral by 4 edges keeps at most 8 vertices; rounding on nearly collinear
// edges can add spurious ones, at most doubling the count per edge, hence 4 * 2^4.
struct SmallPolygon {
  Eigen::Vector2d v[64];
  int n = 0;
};

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double SignedArea(const Eigen::Vector2d* v, int n) {
  double twice = 0;
  for (int i = 0; i < n; ++i) twice += Cross(v[i], v[(i + 1) % n]);
  return twice / 2;
}

// Sutherland-Hodgman: keeps the part of `subject` on the inner side of the directed line a->b.
// Points on the line count as inside, so identical and edge-sharing boxes clip exactly.
void ClipByEdge(const SmallPolygon& subject, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                double orientation, SmallPolygon* out) {
  out->n = 0;
  const Eigen::Vector2d edge = b - a;
  for (int i = 0; i < subject.n; ++i) {
    const Eigen::Vector2d& p = subject.v[i];
    const Eigen::Vector2d& q = subject.v[(i + 1) % subject.n];
    const double dp = orientation * Cross(edge, p - a);
    const double dq = orientation * Cross(edge, q - a);
    if (dp >= 0) out->v[out->n++] = p;
    if ((dp >= 0) != (dq >= 0)) {
      const double t = dp / (dp - dq);
      out->v[out->n++] = p + t * (q - p);
    }
  }
}

}  // namespace

double Overlap2D(const Box2D& a, const Box2D& b, OverlapNormalizer normalizer) {
  const double w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
  const double h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  if (w <= 0 || h <= 0) return 0;
  const double inter = w * h;
  const double a_area = (a.x2 - a.x1) * (a.y2 - a.y1);
  if (normalizer == OverlapNormalizer::kFirst) return inter / a_area;
  const double b_area = (b.x2 - b.x1) * (b.y2 - b.y1);
  return inter / (a_area + b_area - inter);
}

std::array<Eigen::Vector2d, 4> BevCorners(const Box3D& box) {
  const double c = std::cos(box.ry), s = std::sin(box.ry);
  const double dl[4] = {box.l / 2, box.l / 2, -box.l / 2, -box.l / 2};
  const double dw[4] = {box.w / 2, -box.w / 2, -box.w / 2, box.w / 2};
  std::array<Eigen::Vector2d, 4> corners;
  for (int i = 0; i < 4; ++i) {
    corners[i] = Eigen::Vector2d(c * dl[i] + s * dw[i] + box.x, -s * dl[i] + c * dw[i] + box.z);
  }
  return corners;
}

namespace {

// The intersection of two footprints and, when it is not empty, the footprints' own areas as
// the devkit's boost::geometry::area computes them (from the corners, so that a box
// intersected with itself gives an IoU of exactly 1). Corners are computed once per pair.
struct BevParts {
  double inter = 0, area_a = 0, area_b = 0;
};

BevParts IntersectFootprints(const Box3D& a, const Box3D& b) {
  BevParts parts;
  if (!(a.l > 0 && a.w > 0 && b.l > 0 && b.w > 0)) return parts;
  // Boxes whose circumscribed circles are apart cannot meet; most pairs stop here.
  const double dx = a.x - b.x, dz = a.z - b.z;
  const double reach = 0.5 * (std::hypot(a.l, a.w) + std::hypot(b.l, b.w));
  if (dx * dx + dz * dz > reach * reach * (1 + 1e-9)) return parts;

  const std::array<Eigen::Vector2d, 4> ca = BevCorners(a), cb = BevCorners(b);
  SmallPolygon poly, next;
  for (int i = 0; i < 4; ++i) poly.v[i] = ca[i];
  poly.n = 4;
  const double signed_b = SignedArea(cb.data(), 4);
  const double orientation = signed_b > 0 ? 1.0 : -1.0;
  for (int i = 0; i < 4 && poly.n > 0; ++i) {
    ClipByEdge(poly, cb[i], cb[(i + 1) % 4], orientation, &next);
    poly = next;
  }
  if (poly.n < 3) return parts;
  parts.inter = std::fabs(SignedArea(poly.v, poly.n));
  parts.area_a = std::fabs(SignedArea(ca.data(), 4));
  parts.area_b = std::fabs(signed_b);
  return parts;
}

}  // namespace

double BevIntersectionArea(const Box3D& a, const Box3D& b) { return IntersectFootprints(a, b).inter; }

double OverlapBev(const Box3D& a, const Box3D& b, OverlapNormalizer normalizer) {
  const BevParts p = IntersectFootprints(a, b);
  if (p.inter <= 0) return 0;
  if (normalizer == OverlapNormalizer::kFirst) return p.inter / p.area_a;
  return p.inter / (p.area_a + p.area_b - p.inter);
}

double Overlap3D(const Box3D& a, const Box3D& b, OverlapNormalizer normalizer) {
  const double inter_area = BevIntersectionArea(a, b);
  if (inter_area <= 0) return 0;
  const double y_max = std::min(a.y, b.y);
  const double y_min = std::max(a.y - a.h, b.y - b.h);
  const double inter_volume = inter_area * std::max(0.0, y_max - y_min);
  const double a_volume = a.h * a.l * a.w;
  if (normalizer == OverlapNormalizer::kFirst) return inter_volume / a_volume;
  const double b_volume = b.h * b.l * b.w;
  return inter_volume / (a_volume + b_volume - inter_volume);
}

}  // namespace monolss
