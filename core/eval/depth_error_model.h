// How a monocular detector's depth error grows with distance, fitted to real predictions:
// per 5 m bin of ground-truth depth, the median error (bias) and a robust standard deviation
// (1.4826 x median absolute deviation) of z_det - z_gt over Car detections matched to ground
// truth by 2D IoU > 0.5; then sigma(z) = a * z + b * z^2 and bias(z) = c * z^2 (monocular
// detectors underestimate far depths) by least squares weighted by the bin counts.
#pragma once

#include <string>
#include <vector>

#include "monolss/core/depth_error_model.h"
#include "monolss/core/eval/evaluation.h"

namespace monolss::eval {

using monolss::DepthErrorModel;  // the model, in core: what the refiner needs of it

struct DepthErrorBin {
  double z_lo = 0, z_hi = 0;
  int count = 0;
  double median_error = 0;
  double robust_sigma = 0;
};

struct DepthErrorFit {
  std::vector<DepthErrorBin> bins;
  DepthErrorModel model;
  int matched = 0;       // matched ground truth
  int ground_truth = 0;  // ground-truth objects of the class
};

// Each ground-truth object of `type` with the highest-scoring unused detection of that type at
// 2D IoU > 0.5 (the 2D box, so the match does not depend on the 3D estimate being judged).
struct MatchedDepth {
  double z_gt = 0, z_det = 0;
};
std::vector<MatchedDepth> MatchDepths(const std::vector<EvalFrame>& frames, const std::string& type,
                                      int* num_ground_truth = nullptr);

// Mean absolute depth error of the matched objects by ground-truth distance; bin i covers
// [edges[i], edges[i+1]) and the last one [edges.back(), inf).
struct DepthMaeBin {
  double z_lo = 0, z_hi = 0;
  int count = 0;
  double mae = 0;
};
std::vector<DepthMaeBin> DepthMaeByDistance(const std::vector<EvalFrame>& frames,
                                            const std::string& type,
                                            const std::vector<double>& edges = {0, 20, 40});

// frames: ground truth and detections. Bins with fewer than min_count matches are not fitted.
DepthErrorFit FitDepthErrors(const std::vector<EvalFrame>& frames, const std::string& type = "Car",
                             double bin_width = 5, int min_count = 15);

// A PNG of robust sigma (and bias) against depth: the fit's bins as points and the model as a
// curve; an optional second fit (e.g. of synthetic predictions) drawn in another colour.
void PlotDepthErrorFit(const DepthErrorFit& fit, const std::string& label,
                       const DepthErrorFit* other, const std::string& other_label,
                       const std::string& path);

std::string FormatDepthErrorFit(const DepthErrorFit& fit);

}  // namespace monolss::eval
