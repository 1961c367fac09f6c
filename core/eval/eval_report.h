// Presenting an EvalResult: the KITTI-style table, the JSON document, the devkit's stats files.
#pragma once

#include <string>

#include "monolss/core/eval/evaluation.h"

namespace monolss::eval {

// Per class: 2D, AOS, BEV and 3D rows, Easy / Moderate / Hard columns, R40 and R11.
std::string FormatEvalTable(const EvalResult& result);

// The JSON document (docs/evaluation.md):
// {"schema": "monolss.eval/1", "num_frames", "num_detections", "aos_computed",
//  "results": {"<Class>": {"min_overlap": {"2d","bev","3d"}, "num_gt": [e,m,h], "num_det",
//     "<2d|aos|bev|3d>": {"R40": [e,m,h], "R11": [e,m,h], "precision": [[41],[41],[41]]} | null}}}
std::string EvalResultToJson(const EvalResult& result);

// Writes the JSON document to `path` atomically, creating its directory.
void WriteEvalJson(const EvalResult& result, const std::string& path);

// The devkit's own output files in `dir`: stats_<class>_detection.txt (2D),
// _orientation.txt (AOS), _detection_ground.txt (BEV), _detection_3d.txt (3D); three lines
// (easy, moderate, hard) of 41 "%f " values, only for the curves that were evaluated.
void WriteDevkitStats(const EvalResult& result, const std::string& dir);

// The devkit's file name stem of a curve, e.g. "stats_car_detection_ground".
std::string DevkitStatsName(const std::string& class_name, EvalCurve curve);

}  // namespace monolss::eval
