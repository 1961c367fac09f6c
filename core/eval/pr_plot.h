// Precision-recall (and orientation-similarity) curves as PNG images, one per class and metric,
// with the Easy, Moderate and Hard curves of the 41 recall points.
#pragma once

#include <string>

#include "monolss/core/eval/evaluation.h"

namespace monolss::eval {

// Writes DIR/<class>_<2d|aos|bev|3d>.png for every evaluated curve; returns how many.
int WritePrecisionPlots(const EvalResult& result, const std::string& dir);

}  // namespace monolss::eval
