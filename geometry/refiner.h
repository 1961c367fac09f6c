// geometry::Refiner: joint Ceres refinement of the 3D boxes of one image, or of many images that
// share one ground plane (a recording), against their 2D boxes, depth uncertainties, dimension
// and yaw priors, the ground and bird's-eye-view overlap. Works on any detector's KITTI output;
// MonoLSS's sidecars (49 depth samples with sigmas and selection) make the depth term a mixture.
// See docs/refinement.md.
#pragma once

#include <string>
#include <vector>

#include "monolss/core/calibration.h"
#include "monolss/core/detection.h"
#include "monolss/geometry/object_priors.h"
#include "monolss/geometry/refine_options.h"

namespace monolss::geometry {

// One image to refine.
struct RefineInput {
  std::string id;
  ProjectionMatrix P2 = ProjectionMatrix::Zero();
  int width = 0, height = 0;  // image size (for the border test of box sides)
  std::vector<Detection> detections;
};

// What happened to one object.
enum class ObjectOutcome {
  kRefined,        // the solver's box was taken
  kNotRefinable,   // left as is: unknown class, z too small, degenerate box
  kKeptCostRose,   // left as is: its own cost was not lower after the solve
  kKeptNoConvergence,  // left as is: the problem did not converge
  kKeptNotFinite,  // left as is: the solution had a non-finite value
};
const char* ObjectOutcomeName(ObjectOutcome outcome);

struct ObjectSummary {
  ObjectOutcome outcome = ObjectOutcome::kNotRefinable;
  double initial_cost = 0, final_cost = 0;  // the object's own terms
  double depth_change = 0;                  // z after - before, metres
  double location_change = 0;               // |location after - before|, metres
  double yaw_change = 0;                    // radians
};

struct RefineSummary {
  std::string termination;  // Ceres' termination type, or "empty"
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;  // the whole problem
  double seconds = 0;
  GroundPlane ground;  // the estimated plane (the prior when the ground term is off)
  std::vector<ObjectSummary> objects;  // per detection, in input order (per frame, in order)
  int Count(ObjectOutcome outcome) const;
  // One line, as Ceres' Solver::Summary::BriefReport: "N objects: R refined, kept as given: ...".
  std::string BriefReport() const;
};

class Refiner {
 public:
  // Throws Error when the options are invalid.
  explicit Refiner(RefineOptions options, ObjectPriors priors = ObjectPriors::KittiTrainDefaults());

  // One image: its detections refined (same order, same count; 2D boxes and scores unchanged).
  std::vector<Detection> RefineImage(const RefineInput& input, RefineSummary* summary = nullptr) const;

  // Many images sharing one ground plane, solved as one sparse problem (SuiteSparse Schur).
  std::vector<std::vector<Detection>> RefineSequence(const std::vector<RefineInput>& inputs,
                                                     RefineSummary* summary = nullptr) const;

  // Every image on its own, num_threads images at a time.
  std::vector<std::vector<Detection>> RefineImages(const std::vector<RefineInput>& inputs,
                                                   std::vector<RefineSummary>* summaries = nullptr) const;

  const RefineOptions& options() const { return options_; }
  const ObjectPriors& priors() const { return priors_; }

 private:
  // One problem over the given frames (pointers: a frame is not copied to be solved alone).
  std::vector<std::vector<Detection>> Solve(const std::vector<const RefineInput*>& inputs, bool sparse,
                                            RefineSummary* summary) const;
  RefineOptions options_;
  ObjectPriors priors_;
};

}  // namespace monolss::geometry
