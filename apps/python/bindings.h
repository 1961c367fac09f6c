// The bindings of the Python module, one file per part of the library (as pycolmap has them):
// evaluation.cc, refinement.cc, detection.cc, submission.cc, synthetic.cc; module.cc puts them
// together.
#pragma once

#include <string>

#include <pybind11/pybind11.h>

#include "monolss/core/calibration.h"

namespace monolss::python {

void BindEvaluation(pybind11::module_& m);
void BindRefinement(pybind11::module_& m);
void BindDetection(pybind11::module_& m);
void BindSubmission(pybind11::module_& m);
void BindSynthetic(pybind11::module_& m);

// A camera given as a KITTI calibration file or a (3, 4) P2, with the file's checks (finite, a
// plausible camera in KITTI's form); `what` names the argument in errors.
Calibration CameraFrom(const pybind11::handle& value, const std::string& what);

}  // namespace monolss::python
