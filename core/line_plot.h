// Line plots as PNG (training curves: losses and AP per epoch).
#pragma once

#include <string>
#include <vector>

namespace monolss {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
};

// Writes the series on shared axes (log10 y when `log_y`; non-positive values are left out
// there), with a legend. Atomic; throws Error when the file cannot be written.
void WriteLinePlot(const std::string& path, const std::string& title, const std::string& x_label,
                   const std::vector<PlotSeries>& series, bool log_y = false);

}  // namespace monolss
