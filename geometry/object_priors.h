// What the refiner knows before it sees a detection: per-class dimension statistics and the
// ratio between a labelled 2D box and the projection of its 3D box, both measured on KITTI's
// training labels (the numbers and how to recompute them: docs/refinement.md), and a prior on
// the ground plane under the camera.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace monolss::geometry {

// Statistics of log(h), log(w), log(l) for one class.
struct DimensionPrior {
  double mean_log[3] = {0, 0, 0};  // h, w, l
  double std_log[3] = {0, 0, 0};
  int count = 0;
};

// The ground under the camera as y = a + b * x + c * z in the rectified camera frame (y down):
// a is the camera height above the ground, b the roll, c the pitch slope.
struct GroundPlane {
  double a = 0, b = 0, c = 0;
  double HeightAt(double x, double z) const { return a + b * x + c * z; }
};

struct ObjectPriors {
  std::map<std::string, DimensionPrior> dimensions;  // by class name
  // Projected 3D box extent / labelled 2D box extent for unoccluded, untruncated objects
  // (median): labelled boxes are slightly tighter than the projected corners.
  double box_height_ratio = 1.0;
  double box_width_ratio = 1.0;
  GroundPlane ground_mean;      // the plane fitted to all training Cars' bottom centres
  GroundPlane ground_std;       // spread of the per-recording planes (a, b, c)
  double ground_residual = 0;   // spread of single bottom centres about the plane, metres

  // The numbers measured on KITTI's train split (ImageSets/train.txt, 3712 frames).
  static ObjectPriors KittiTrainDefaults();
  // Nullptr for a class without statistics.
  const DimensionPrior* Dimensions(const std::string& type) const;
};

// Recomputes the priors from label and calibration files (ROOT/training/label_2, calib) over
// the given ids: what KittiTrainDefaults() holds, measured on train.
ObjectPriors MeasureObjectPriors(const std::string& kitti_root, const std::vector<std::string>& ids);

}  // namespace monolss::geometry
