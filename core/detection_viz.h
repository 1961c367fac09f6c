// A picture of one frame's detections: the image with the projected 3D boxes, a bird's-eye-view
// panel (x -30..30 m, z 0..70 m) with the boxes' footprints, and for each detection its 7x7 LSS
// selection map (when the detections carry samples), numbered like the boxes.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "monolss/core/calibration.h"
#include "monolss/core/detection.h"

namespace monolss {

cv::Mat DrawDetectionPanel(const cv::Mat& bgr_image, const std::vector<Detection>& detections,
                           const Calibration& calib);

}  // namespace monolss
