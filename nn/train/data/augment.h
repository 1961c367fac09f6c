// Training augmentation as the official dataset does it (lib/datasets/kitti.py), with its two
// defects fixable: random horizontal flip (image, labels and camera), random crop/scale through
// the one affine that image and targets share, and MixUp3D (blend with a partner frame of
// identical intrinsics, labels unioned). Torch-free; every draw comes from the caller's
// generator, so a run is reproducible and resumable.
#pragma once

#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "monolss/core/box3d.h"
#include "monolss/core/kitti_label.h"

namespace monolss::train {

struct AugmentOptions {
  double flip = 0, crop = 0, mixup = 0;  // probabilities (official: 0.5, 0.5, 0.5)
  double scale = 0.4, shift = 0.1;       // crop size x clip(N(0,1)*scale + 1, 1 +- scale); centre shift
  // The camera of a flipped image: "exact" mirrors the principal point (u -> W - 1 - u for P2 and
  // the boxes alike); "official" refits P2 by SVD to 8 mirrored points and flips boxes as W - x,
  // as the official code does (about a pixel off).
  std::string flip_camera = "exact";
  // MixUp3D blend weight of the partner: 0.5 (official) or, with beta_alpha > 0, drawn from
  // Beta(beta_alpha, beta_alpha).
  double beta_alpha = 0;
  std::string Validate() const;  // empty when valid
};

struct AugmentDraw {
  bool flip = false, crop = false, mix = false;
  double crop_factor = 1, shift_x = 0, shift_y = 0;  // crop size factor; shifts as image fractions
  double lambda = 0.5;                                // the partner's blend weight
  std::string partner;                                // the MixUp3D partner's id (mix only)
};

// The official order of draws: mix, flip, crop (size factor, then x and y shifts).
AugmentDraw DrawAugmentation(const AugmentOptions& options, std::mt19937_64& rng);

// A flipped image's camera, either way (see AugmentOptions::flip_camera).
ProjectionMatrix FlipCameraExact(const ProjectionMatrix& p2, int image_width);
ProjectionMatrix FlipCameraOfficial(const ProjectionMatrix& p2, int image_width, int image_height);

// Flipped labels: x1, x2 mirrored (W - 1 - x exact, W - x official), ry -> pi - ry wrapped,
// x -> -x, alpha recomputed from the mirrored box.
void FlipObjects(std::vector<KittiObject>* objects, int image_width, bool exact);

// PIL's Image.blend(a, b, alpha) for 8-bit images of the same size: a + alpha (b - a), truncated.
cv::Mat BlendLikePil(const cv::Mat& a, const cv::Mat& b, double alpha);

}  // namespace monolss::train
