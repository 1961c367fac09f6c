// What the refiner optimises and how: each residual term switchable with its sigma, the robust
// loss, the solver budget and the safety bounds. See docs/refinement.md.
#pragma once

#include <array>
#include <string>

#include "monolss/core/depth_error_model.h"

namespace monolss::geometry {

// The residual terms, each in square-root-information form r = (value - expected) / sigma.
enum class RefineTerm {
  kBox2D,     // projected corner extremes vs the detected 2D box's sides (not at the border)
  kCentre,    // the projected 3D centre stays on the detector's projected centre (a keypoint)
  kDepth,     // z vs the detection's depth: the 49-sample mixture, or one Gaussian
  kDims,      // log dimensions vs the detection's and the class statistics
  kYaw,       // yaw vs the detection's yaw
  kGround,    // bottom centres on a shared ground plane (height, roll, pitch) with a prior
  kOverlap,   // no two objects inside each other in bird's-eye view
};
inline constexpr int kNumRefineTerms = 7;
const char* RefineTermName(RefineTerm term);  // "box2d", "centre", ...
// Throws Error for an unknown name.
RefineTerm ParseRefineTerm(const std::string& name);

enum class RobustLoss { kNone, kHuber, kCauchy };

struct TermOptions {
  bool enabled = true;
  double sigma = 1;  // in the term's unit (see RefineOptions' defaults)
};

struct RefineOptions {
  // Defaults (docs/refinement.md says where each comes from).
  std::array<TermOptions, kNumRefineTerms> terms = {{
      {true, 4.0},   // box2d: pixels, plus box_sigma_relative x the box size
      {true, 1.5},   // centre: pixels
      {true, 1.0},   // depth: multiplies the depth sigma (of the samples or the model)
      {true, 0.05},  // dims: log units around the detection's dimensions
      {true, 0.10},  // yaw: radians
      {true, 0.10},  // ground: metres between a bottom centre and the plane
      {false, 0.10}, // overlap: metres of interpenetration (off: see docs/refinement.md)
  }};
  double box_sigma_relative = 0.05;
  double border_margin_px = 3;  // a box side this close to the image border is not used
  bool use_depth_samples = true;  // the sidecar's 49-sample mixture when present
  DepthErrorModel depth_model;  // sigma(z) when a detection has no sigma of its own
  // Multiplies depth_model's sigma. The model describes a monocular detector; boxes from a
  // LiDAR-accurate detector want ~0.1 (docs/refinement.md has the measurements).
  double depth_sigma_scale = 1.0;
  double min_depth_sigma = 0.1;   // metres

  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 1.0;  // in sigmas
  int max_iterations = 100;
  int num_threads = 1;  // frames refined in parallel (each problem is solved on one thread)

  // Safety bounds on the change of each object (the solver cannot leave them).
  double max_depth_change_relative = 0.15;  // |dz| <= this x z
  double max_lateral_change = 1.0;          // metres, x and y
  double max_yaw_change = 0.5;              // radians
  double max_log_dim_change = 0.2;          // each log dimension

  TermOptions& term(RefineTerm t) { return terms[static_cast<int>(t)]; }
  const TermOptions& term(RefineTerm t) const { return terms[static_cast<int>(t)]; }
  bool enabled(RefineTerm t) const { return term(t).enabled; }

  // Empty when valid, else what is wrong.
  std::string Validate() const;
};

}  // namespace monolss::geometry
