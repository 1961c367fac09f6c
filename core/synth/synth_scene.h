// Synthetic KITTI-format street scenes: a real KITTI camera ~1.65 m above a slightly pitched and
// rolled ground plane, a road with lanes, and cars, vans, trucks, pedestrians and cyclists
// standing on the ground without overlapping in bird's-eye view. GenerateScene draws a scene and
// its KITTI labels (truncation and occlusion from the objects' projected silhouettes); the
// renderer (synth_render.h) paints it. Everything is deterministic for (seed, frame index).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monolss/core/camera.h"
#include "monolss/core/synth/kitti_cameras.h"
#include "monolss/core/kitti_label.h"

namespace monolss::synth {

struct SynthSceneOptions {
  std::vector<std::string> classes = {"Car", "Van", "Truck", "Pedestrian", "Cyclist"};
  int width = 0, height = 0;  // 0: the camera's own KITTI image size
  // A camera of one's own (pinhole; needs width and height) instead of KITTI's four.
  std::optional<Camera> camera;
  // Labels: objects whose 2D box is shorter than this, or farther than max_label_depth, become
  // DontCare regions (KITTI leaves such objects unannotated).
  double min_label_height = 15;
  double max_label_depth = 65;

  std::string Validate() const;  // empty when valid
};

// The ground plane: points X with normal . X = height (normal points down, |normal| = 1).
struct GroundPlane {
  Eigen::Vector3d normal{0, 1, 0};
  double height = 1.65;
  double YAt(double x, double z) const {
    return (height - normal.x() * x - normal.z() * z) / normal.y();
  }
};

struct SynthObject {
  std::string type;
  Box3D box;
  std::array<double, 3> colour{};  // BGR 0..255, the body or clothes
  double phase = 0;                // walking/pedalling phase of articulated shapes
  double speed = 0;                // m/s along its heading, in sequences (parked: 0)
  // Set by GenerateScene from the silhouettes:
  double truncation = 0;         // fraction of the projected silhouette outside the image
  double occluded_fraction = 0;  // fraction of the in-image silhouette hidden by nearer objects
};

struct SynthScene {
  int camera_index = 0;  // into KittiCameras(); -1: SynthSceneOptions::camera
  Calibration calib;
  int width = 0, height = 0;
  GroundPlane ground;
  double road_x0 = 0, road_slope = 0, road_half_width = 5;  // road centre x = x0 + slope * z
  std::array<double, 3> light{0.3, -0.8, -0.5};             // direction towards the light
  double exposure = 1;
  uint64_t appearance_seed = 0;  // textures and noise
  std::vector<SynthObject> objects;  // every placed object, far to near (painter's order)
  std::vector<KittiObject> labels;   // KITTI labels (visible objects and DontCare regions)
};

SynthScene GenerateScene(uint64_t seed, int frame_index, const SynthSceneOptions& options = {});

// Frame `step` of a short drive at KITTI's 10 Hz: the scene of sequence `sequence_index` (as
// GenerateScene draws it), its vehicles, cyclists and pedestrians moved along their headings at
// their speeds, and the camera driven along the road; the road's grade changes slowly (the
// ground plane turns by a few degrees over ten seconds). Objects that leave the view drop out of
// the labels.
SynthScene GenerateSequenceFrame(uint64_t seed, int sequence_index, int step, const SynthSceneOptions& options = {});
inline constexpr double kSequenceFrameSeconds = 0.1;

// The convex hull of the projected 3D box of an object (pixels, unclipped), or empty when a
// corner is not in front of the camera.
std::vector<Eigen::Vector2d> ProjectedHull(const Box3D& box, const ProjectionMatrix& P);

// KITTI's occlusion level from the hidden fraction of an object's silhouette:
// 0 (< 0.15 hidden), 1 partly (< 0.5), 2 largely.
int OcclusionLevel(double occluded_fraction);

// A per-(seed, frame) random stream seed (SplitMix64 of both).
uint64_t FrameSeed(uint64_t seed, int frame_index, uint64_t stream);

}  // namespace monolss::synth
