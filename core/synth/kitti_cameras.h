// The four calibrations of the KITTI object benchmark (one per recording day) and their
// rectified image sizes. Values are KITTI's own (training calib files and kitti/SOURCE.md).
#pragma once

#include <string>
#include <vector>

#include "monolss/core/calibration.h"

namespace monolss::synth {

struct KittiCamera {
  std::string day;  // "2011_09_26", ...
  Calibration calib;
  int width = 0, height = 0;
  double share = 0;  // fraction of KITTI's 7481 training frames from that day
};

const std::vector<KittiCamera>& KittiCameras();

}  // namespace monolss::synth
