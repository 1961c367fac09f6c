// One training frame as the official dataset returns it: the network input (the same affine and
// PIL-exact resampling as inference), P2, the coordinate range of the crop, and the encoded
// targets. Torch-free.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "monolss/core/box3d.h"
#include "monolss/core/kitti_root.h"
#include "monolss/nn/train/data/augment.h"
#include "monolss/nn/train/data/train_targets.h"

namespace monolss::train {

struct TrainFrame {
  std::string id;
  int image_width = 0, image_height = 0;
  cv::Mat rgb_u8;                      // input_height x input_width RGB, after the affine
  std::vector<float> chw;              // normalised network input
  ProjectionMatrix p2 = ProjectionMatrix::Zero();
  std::array<float, 4> coord_range{};  // x0, y0, x1, y1 of the crop in image pixels
  FrameTargets targets;
  AugmentDraw augment;  // what was applied
};

struct FrameGeometry {
  int input_width = 1280, input_height = 384;
  TargetOptions targets;  // its grid must be the input size / downsample
  std::string Validate() const;  // empty when valid
};

// Reads image, calibration and labels of `id` from the training part of a KITTI root and
// encodes them, augmented as `draw` says (default: none, the whole image is the crop). Throws
// Error naming the file.
TrainFrame LoadTrainFrame(const KittiRoot& root, const std::string& id, const FrameGeometry& geometry,
                          const AugmentDraw& draw = {}, const std::string& flip_camera = "exact");

// The frames of one split with what MixUp3D pairs them by: P2's intrinsics (as float32, the
// official comparison) and the number of label lines. Partners come only from this split.
class SplitFrames {
 public:
  SplitFrames(const KittiRoot& root, std::vector<std::string> ids);
  const std::vector<std::string>& ids() const { return ids_; }
  // The official search: up to `tries` random frames of the split; the first with exactly the
  // same cu, cv, fu, fv and fewer than 50 label lines together with `id`'s (never `id` itself).
  std::optional<std::string> FindPartner(const std::string& id, std::mt19937_64& rng, int tries = 50) const;

 private:
  struct Info {
    std::array<float, 4> intrinsics;
    int label_lines;
  };
  std::vector<std::string> ids_;
  std::map<std::string, Info> info_;
};

}  // namespace monolss::train
