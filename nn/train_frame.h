// One training frame as the official dataset returns it: the network input (the same affine and
// PIL-exact resampling as inference), P2, the coordinate range of the crop, and the encoded
// targets. Torch-free.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/box3d.h"
#include "core/kitti_root.h"
#include "nn/train_targets.h"

namespace monolss::nn {

struct TrainFrame {
  std::string id;
  int image_width = 0, image_height = 0;
  cv::Mat rgb_u8;                      // input_height x input_width RGB, after the affine
  std::vector<float> chw;              // normalised network input
  ProjectionMatrix p2 = ProjectionMatrix::Zero();
  std::array<float, 4> coord_range{};  // x0, y0, x1, y1 of the crop in image pixels
  FrameTargets targets;
};

struct FrameGeometry {
  int input_width = 1280, input_height = 384;
  TargetOptions targets;  // its grid must be the input size / downsample
  std::string Validate() const;  // empty when valid
};

// Reads image, calibration and labels of `id` from the training part of a KITTI root and
// encodes them without augmentation (the whole image is the crop). Throws Error naming the file.
TrainFrame LoadTrainFrame(const KittiRoot& root, const std::string& id, const FrameGeometry& geometry);

}  // namespace monolss::nn
