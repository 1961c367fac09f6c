// The --classes and --overlaps strings of `monolss eval` and `monolss refine-eval`, parsed into
// the evaluation pipeline's ClassOverlaps (which checks the classes and values).
#pragma once

#include <string>

#include "monolss/apps/pipeline/evaluation.h"

namespace monolss::apps {

// classes: comma-separated names ("Car,Pedestrian"). overlaps: "official", "loose",
// "A,B,C" (2D, BEV, 3D for every class), or "Class:A,B,C[;Class:A,B,C]" (those classes changed,
// the others official). Throws Error with the offending text.
// The pipeline's defaults as these strings: "Car,Pedestrian,Cyclist" and "official".
std::string DefaultClassesText();
std::string DefaultOverlapsText();

pipeline::ClassOverlaps ParseClassOverlaps(const std::string& classes, const std::string& overlaps);

}  // namespace monolss::apps
