// The reports of refinement runs: before/after AP side by side, and depth error by distance.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/eval/evaluation.h"

namespace monolss::pipeline {

inline const char* const kDifficulties[3] = {"Easy", "Mod", "Hard"};

// Classes with detections, side by side: before, after, change (R40).
std::string FormatSideBySide(const eval::EvalResult& before, const eval::EvalResult& after);

std::string FormatDepthMae(const std::string& type, const std::vector<eval::DepthMaeBin>& before,
                           const std::vector<eval::DepthMaeBin>& after);
nlohmann::json DepthMaeJson(const std::vector<eval::DepthMaeBin>& before,
                            const std::vector<eval::DepthMaeBin>& after);

}  // namespace monolss::pipeline
