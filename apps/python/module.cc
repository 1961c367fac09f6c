// The `monolss` Python module's native part (_monolss): evaluation, refinement, detection and
// synthetic data over the pipelines and libraries. Long calls release the GIL; monolss::Error
// becomes monolss.Error (a ValueError) with the same file/line/field message, and so do file
// system refusals (permission, full disk), with the path.
#include <filesystem>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "monolss/core/error.h"

namespace monolss::python {
namespace py = pybind11;

Calibration CameraFrom(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::str>(value)) return ReadCalibrationFile(value.cast<std::string>());
  const auto P2 = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!P2 || P2.ndim() != 2 || P2.shape(0) != 3 || P2.shape(1) != 4) {
    throw Error(what + ": expected a (3, 4) array or a KITTI calibration file");
  }
  ProjectionMatrix matrix;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) matrix(r, c) = P2.at(r, c);
  return CalibrationFromP2(matrix, what);
}

PYBIND11_MODULE(_monolss, m) {
  m.doc() = "monolss: MonoLSS detection, Ceres refinement and devkit-exact KITTI evaluation";
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  error.attr("__doc__") =
      "Bad input or an option out of range: the message names the file, line and field (or the Python "
      "argument), as the `monolss` command's errors do. A ValueError. Refused file system operations "
      "(permission, a full disk) come as monolss.Error too, naming the path.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    } catch (const std::filesystem::filesystem_error& e) {  // permission, full disk: the user's to fix
      std::string paths = e.path1().string();
      if (!e.path2().empty()) paths += " -> " + e.path2().string();
      PyErr_SetString(error.ptr(), (paths + ": " + e.code().message()).c_str());
    }
  });
  BindEvaluation(m);
  BindRefinement(m);
  BindDetection(m);
  BindSubmission(m);
  BindSynthetic(m);
}

}  // namespace monolss::python
