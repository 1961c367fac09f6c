// Overlap measures with the KITTI devkit's exact conventions.
//   2D:  intersection / union of image boxes, no +1 pixel convention.
//   BEV: rotated rectangles (x, z, l, w, ry) in the ground plane, intersected by exact
//        double-precision convex polygon clipping (correct for identical boxes, shared and
//        collinear edges, containment and touching corners).
//   3D:  BEV intersection times the vertical overlap; y points down and a box spans [y - h, y].
#pragma once

#include <array>

#include <Eigen/Core>

#include "monolss/core/box2d.h"
#include "monolss/core/box3d.h"

namespace monolss {

// What the intersection is divided by: the union (IoU), or the first box's own size (the
// devkit's criterion 0, used to test detections against DontCare regions).
enum class OverlapNormalizer { kUnion, kFirst };

double Overlap2D(const Box2D& a, const Box2D& b,
                 OverlapNormalizer normalizer = OverlapNormalizer::kUnion);
double OverlapBev(const Box3D& a, const Box3D& b,
                  OverlapNormalizer normalizer = OverlapNormalizer::kUnion);
double Overlap3D(const Box3D& a, const Box3D& b,
                 OverlapNormalizer normalizer = OverlapNormalizer::kUnion);

inline double Iou2D(const Box2D& a, const Box2D& b) { return Overlap2D(a, b); }
inline double IouBev(const Box3D& a, const Box3D& b) { return OverlapBev(a, b); }
inline double Iou3D(const Box3D& a, const Box3D& b) { return Overlap3D(a, b); }

// The ground-plane footprint (x, z) of a box, in the devkit's corner order.
std::array<Eigen::Vector2d, 4> BevCorners(const Box3D& box);

// Area of the intersection of two boxes' footprints; 0 when a box has l <= 0 or w <= 0.
double BevIntersectionArea(const Box3D& a, const Box3D& b);

}  // namespace monolss
