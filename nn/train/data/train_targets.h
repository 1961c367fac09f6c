// Training targets of one frame, encoded exactly as the official dataset does
// (lib/datasets/kitti.py, KITTI.__getitem__): object filters, CenterNet heatmap Gaussians at the
// projected 3D centre, 2D offset/size, 3D offset, size residual, 12-bin heading of alpha, depth,
// and mask_2d, with the official float32 roundings. Torch-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "monolss/core/box3d.h"
#include "monolss/core/kitti_label.h"

namespace monolss::train {

inline constexpr int kNumClasses = 3;  // 0 Pedestrian, 1 Car, 2 Cyclist
inline constexpr int kHeadingBins = 12;

struct TargetOptions {
  int out_width = 320, out_height = 96;  // the heatmap grid (input / downsample)
  int downsample = 4;
  int max_objects = 50;
  // Also draw Van and Truck into the Car heatmap, without regression targets (official
  // class_merging; off in the official recipe).
  bool class_merging = false;
  // Mean [h, w, l] per class (Pedestrian, Car, Cyclist), subtracted from the label's size.
  std::array<std::array<double, 3>, kNumClasses> class_mean_sizes = {
      {{1.76255119, 0.66068622, 0.84422524},
       {1.52563191462, 1.62856739989, 3.88311640418},
       {1.73698127, 0.59706367, 1.76282397}}};
};

// Per-slot arrays are max_objects long; unused slots are 0 (mask 0).
struct FrameTargets {
  int width = 0, height = 0, max_objects = 0;
  std::vector<float> heatmap;  // kNumClasses x height x width
  std::vector<float> depth, heading_res;
  std::vector<std::array<float, 2>> size_2d, offset_2d, offset_3d;
  std::vector<std::array<float, 3>> size_3d;
  std::vector<int64_t> indices, heading_bin, cls_ids;
  std::vector<uint8_t> mask_2d;
  int NumObjects() const;  // slots with mask_2d set
};

FrameTargets EmptyTargets(const TargetOptions& options);

// The official angle2class: (bin, residual) of an angle, bins of 30 degrees centred on
// multiples of 30 degrees.
void AngleToClass(double angle, int64_t* bin, double* residual);

// The official gaussian_radius((w, h), 0.7) in feature pixels, with its float32 roundings.
double GaussianRadius(float width, float height);

// The official draw_umich_gaussian(heatmap, centre, radius): max-merges a Gaussian of
// sigma = (2r + 1) / 6 centred on an integer cell into one class plane.
void DrawGaussian(float* plane, int width, int height, int cx, int cy, int radius);

// Encodes the objects of one label file into slots first_slot + i for i < count (the official
// loop over min(len(objects), room) label lines, skipping the ones it filters). `p2` is the
// frame's (possibly flipped) camera, `affine` the image-to-input 2x3 map (row-major), the
// same as the image's. Returns how many objects got regression targets.
int EncodeObjects(const std::vector<KittiObject>& objects, int first_slot, int count,
                  const ProjectionMatrix& p2, const std::array<double, 6>& affine,
                  const TargetOptions& options, FrameTargets* targets);

}  // namespace monolss::train
