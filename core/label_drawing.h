// Drawing KITTI labels or detections onto an image: the projected 3D box (front face marked),
// the 2D box, and DontCare regions; used by previews and visualisations.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "core/kitti_label.h"

namespace monolss {

void DrawLabels(const std::vector<KittiObject>& objects, const ProjectionMatrix& P,
                cv::Mat* image);

// A grid of images (resized to `cell_width`), two per row.
cv::Mat ContactSheet(const std::vector<cv::Mat>& images, int cell_width = 620);

}  // namespace monolss
