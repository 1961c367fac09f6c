#include "monolss/geometry/refine_options.h"

#include <cmath>

#include <fmt/format.h>

#include "monolss/core/error.h"

namespace monolss::geometry {
namespace {
const char* const kTermNames[kNumRefineTerms] = {"box2d", "centre", "depth", "dims",
                                                 "yaw",   "ground", "overlap"};

bool Positive(double v) { return std::isfinite(v) && v > 0; }
}  // namespace

const char* RefineTermName(RefineTerm term) { return kTermNames[static_cast<int>(term)]; }

RefineTerm ParseRefineTerm(const std::string& name) {
  for (int i = 0; i < kNumRefineTerms; ++i) {
    if (name == kTermNames[i]) return static_cast<RefineTerm>(i);
  }
  throw Error(fmt::format(
      "unknown refinement term '{}' (known: box2d, centre, depth, dims, yaw, ground, overlap)",
      name));
}

std::string RefineOptions::Validate() const {
  for (int i = 0; i < kNumRefineTerms; ++i) {
    if (!Positive(terms[i].sigma)) {
      return fmt::format("the sigma of term {} must be positive (got {})", kTermNames[i],
                         terms[i].sigma);
    }
  }
  if (!(box_sigma_relative >= 0)) return "box_sigma_relative must be >= 0";
  if (!(border_margin_px >= 0)) return "border_margin_px must be >= 0";
  if (!Positive(min_depth_sigma)) return "min_depth_sigma must be positive";
  if (!Positive(depth_sigma_scale)) return "depth_sigma_scale must be positive";
  if (!Positive(loss_scale)) return "loss_scale must be positive";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (num_threads < 0) return "num_threads must be >= 0";
  if (!Positive(max_depth_change_relative) || max_depth_change_relative >= 1) {
    return "max_depth_change_relative must be in (0, 1)";
  }
  if (!Positive(max_lateral_change)) return "max_lateral_change must be positive";
  if (!Positive(max_yaw_change) || max_yaw_change > 1.5) {
    return "max_yaw_change must be in (0, 1.5] radians";
  }
  if (!Positive(max_log_dim_change)) return "max_log_dim_change must be positive";
  if (!(depth_model.sigma_linear >= 0 && depth_model.sigma_quadratic >= 0)) {
    return "the depth model's sigma coefficients must be >= 0";
  }
  return "";
}

}  // namespace monolss::geometry
