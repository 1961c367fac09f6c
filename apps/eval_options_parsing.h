// Turning the eval command's --classes and --overlaps strings into EvalClass lists.
#pragma once

#include <string>
#include <vector>

#include "monolss/core/eval/evaluation.h"

namespace monolss::apps {

// classes: comma-separated names ("Car,Pedestrian"). overlaps: "official", "loose",
// "A,B,C" (2D, BEV, 3D for every class), or "Class:A,B,C[;Class:A,B,C]" (those classes changed,
// the others official). Throws Error with the offending text.
std::vector<eval::EvalClass> ParseEvalClasses(const std::string& classes, const std::string& overlaps);

}  // namespace monolss::apps
