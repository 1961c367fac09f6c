// How a monocular detector's depth error grows with distance: sigma(z) = a z + b z^2 and
// bias(z) = c z^2. The refiner weighs depths by it and synthetic predictions draw from it; the
// fit itself (eval/depth_error_model.h) needs the evaluator, the model does not.
#pragma once

namespace monolss {

struct DepthErrorModel {
  // Defaults: the fit to the MonoDLE-based predictions on val_dev (1885 frames) in the shared
  // KITTI data, `monolss synth fit-errors` (see docs/synthetic.md).
  double sigma_linear = 0.042570;      // a
  double sigma_quadratic = 0.0001438;  // b
  double bias_quadratic = -0.0005959;  // c
  double Sigma(double z) const { return sigma_linear * z + sigma_quadratic * z * z; }
  double Bias(double z) const { return bias_quadratic * z * z; }
};

}  // namespace monolss
