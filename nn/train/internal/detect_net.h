// Internal (torch): detection with the LibTorch network in memory, eager (the trainer's
// in-process evaluation): the official test-time preprocessing, the network in eval mode,
// decoding, and the per-sample depth extras of each detection. The caller sets eval mode and
// serialises calls.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "monolss/core/calibration.h"
#include "monolss/core/detection.h"
#include "monolss/nn/detect/detector.h"  // DetectorOptions
#include "monolss/nn/train/internal/monolss_net.h"

namespace monolss::train {

std::vector<std::vector<Detection>> DetectWithNetwork(MonoLssNetImpl& net, const detect::DetectorOptions& options,
                                                     const std::vector<cv::Mat>& images,
                                                     const std::vector<Calibration>& calibs);

}  // namespace monolss::train
