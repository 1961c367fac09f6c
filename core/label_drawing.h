// Drawing KITTI labels or detections onto an image: the projected 3D box (front face marked),
// the 2D box, and DontCare regions; used by previews and visualisations.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "monolss/core/kitti_label.h"

namespace monolss {

// Each object in its class colour, or all in `colour` when given.
void DrawLabels(const std::vector<KittiObject>& objects, const ProjectionMatrix& P,
                cv::Mat* image, const cv::Scalar* colour = nullptr, int thickness = 1);

// Before/after refinement on one frame: the image with ground truth (white), the input boxes
// (red) and the refined boxes (green), and beside it a bird's-eye view of the same footprints.
cv::Mat DrawRefinementComparison(const cv::Mat& bgr_image, const ProjectionMatrix& P,
                                 const std::vector<KittiObject>& ground_truth,
                                 const std::vector<KittiObject>& before,
                                 const std::vector<KittiObject>& after);

// A grid of images (resized to `cell_width`), two per row.
cv::Mat ContactSheet(const std::vector<cv::Mat>& images, int cell_width = 620);

}  // namespace monolss
