#include "monolss/apps/pipeline/internal/refine_report.h"

#include <cmath>

#include <fmt/format.h>

namespace monolss::pipeline {

std::string FormatSideBySide(const eval::EvalResult& before, const eval::EvalResult& after) {
  std::string out;
  for (size_t c = 0; c < before.classes.size(); ++c) {
    const eval::ClassEvaluation& b = before.classes[c];
    const eval::ClassEvaluation& a = after.classes[c];
    if (b.num_det == 0) continue;
    out += fmt::format("{} (AP R40, min overlap {:.2f} / {:.2f} / {:.2f})\n", b.spec.name,
                       b.spec.min_overlap[0], b.spec.min_overlap[1], b.spec.min_overlap[2]);
    out += fmt::format("{:<6}{:>24}{:>24}{:>24}\n", "", "before", "refined", "change");
    out += fmt::format("{:<6}", "");
    for (int k = 0; k < 3; ++k) {
      for (const char* d : kDifficulties) out += fmt::format("{:>8}", d);
    }
    out += "\n";
    for (eval::EvalCurve curve : {eval::EvalCurve::kImage, eval::EvalCurve::kAos, eval::EvalCurve::kBev, eval::EvalCurve::k3D}) {
      const eval::MetricCurves& mb = b.curves[static_cast<int>(curve)];
      const eval::MetricCurves& ma = a.curves[static_cast<int>(curve)];
      if (!mb.evaluated || !ma.evaluated) continue;
      out += fmt::format("{:<6}", eval::CurveName(curve));
      for (int d = 0; d < 3; ++d) out += fmt::format("{:>8.2f}", mb.ap_r40[d]);
      for (int d = 0; d < 3; ++d) out += fmt::format("{:>8.2f}", ma.ap_r40[d]);
      for (int d = 0; d < 3; ++d) out += fmt::format("{:>+8.2f}", ma.ap_r40[d] - mb.ap_r40[d]);
      out += "\n";
    }
    out += "\n";
  }
  return out;
}

nlohmann::json DepthMaeJson(const std::vector<eval::DepthMaeBin>& before, const std::vector<eval::DepthMaeBin>& after) {
  nlohmann::json bins = nlohmann::json::array();
  for (size_t i = 0; i < before.size(); ++i) {
    bins.push_back({{"z_lo", before[i].z_lo},
                    {"z_hi", std::isfinite(before[i].z_hi) ? nlohmann::json(before[i].z_hi) : nullptr},
                    {"count", before[i].count},
                    {"mae_before", before[i].mae},
                    {"mae_after", after[i].mae}});
  }
  return bins;
}

std::string FormatDepthMae(const std::string& type, const std::vector<eval::DepthMaeBin>& before,
                           const std::vector<eval::DepthMaeBin>& after) {
  std::string out = fmt::format("{} depth MAE (m) of detections matched at 2D IoU > 0.5\n", type);
  out += fmt::format("{:<10}{:>8}{:>10}{:>10}{:>10}\n", "range", "matched", "before", "refined",
                     "change");
  for (size_t i = 0; i < before.size(); ++i) {
    const std::string range = std::isfinite(before[i].z_hi)
                                  ? fmt::format("{:g}-{:g} m", before[i].z_lo, before[i].z_hi)
                                  : fmt::format("{:g}+ m", before[i].z_lo);
    out += fmt::format("{:<10}{:>8}{:>10.3f}{:>10.3f}{:>+10.3f}\n", range, before[i].count,
                       before[i].mae, after[i].mae, after[i].mae - before[i].mae);
  }
  return out + "\n";
}

}  // namespace monolss::pipeline
