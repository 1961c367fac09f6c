#include "monolss/geometry/refiner.h"

#include <chrono>
#include <deque>
#include <cmath>
#include <memory>

#include <ceres/ceres.h>
#include <fmt/format.h>

#include "monolss/core/error.h"
#include "monolss/core/iou.h"
#include "monolss/core/parallel.h"
#include "monolss/geometry/internal/refine_costs.h"

namespace monolss::geometry {
namespace {

// The smallest z of an object (and of each of its corners) the refiner works with.
constexpr double kMinDepth = 1.0;
constexpr double kMinCornerDepth = 0.5;

// One object's parameter blocks and bookkeeping.
struct ObjectState {
  int frame = 0, index = 0;
  bool refinable = false;
  double p[kObjectParameters] = {0, 0, 0, 0, 0, 0, 0};
  std::vector<ceres::ResidualBlockId> own_blocks;  // the terms of this object alone
};

ceres::LossFunction* MakeLoss(const RefineOptions& o) {
  switch (o.loss) {
    case RobustLoss::kHuber: return new ceres::HuberLoss(o.loss_scale);
    case RobustLoss::kCauchy: return new ceres::CauchyLoss(o.loss_scale);
    case RobustLoss::kNone: return nullptr;
  }
  return nullptr;
}

bool Finite(const Box3D& b) {
  return std::isfinite(b.h) && std::isfinite(b.w) && std::isfinite(b.l) && std::isfinite(b.x) &&
         std::isfinite(b.y) && std::isfinite(b.z) && std::isfinite(b.ry);
}

Box3D BoxFromState(const ObjectState& s) {
  Box3D b;
  b.h = std::exp(s.p[kLogH]), b.w = std::exp(s.p[kLogW]), b.l = std::exp(s.p[kLogL]);
  b.x = s.p[kX], b.y = s.p[kY], b.z = s.p[kZ];
  b.ry = s.p[kYaw];
  return b;
}

double OwnCost(ceres::Problem& problem, const ObjectState& s) {
  double total = 0;
  for (ceres::ResidualBlockId id : s.own_blocks) {
    double cost = 0;
    if (!problem.EvaluateResidualBlock(id, true, &cost, nullptr, nullptr)) {
      return std::numeric_limits<double>::infinity();
    }
    total += cost;
  }
  return total;
}

// Builds the residual blocks of one image's objects on the given plane block.
class ProblemBuilder {
 public:
  ProblemBuilder(const RefineOptions& options, const ObjectPriors& priors, ceres::Problem* problem)
      : o_(options), priors_(priors), problem_(problem) {}

  void AddFrame(const RefineInput& input, int frame, double* plane, std::deque<ObjectState>* states) {
    const size_t first = states->size();
    for (size_t i = 0; i < input.detections.size(); ++i) {
      states->push_back(MakeState(input.detections[i], frame, static_cast<int>(i)));
      ObjectState& s = states->back();
      if (s.refinable) AddObject(input, input.detections[i], plane, &s);
    }
    if (!o_.enabled(RefineTerm::kOverlap)) return;
    for (size_t a = first; a < states->size(); ++a) {
      for (size_t b = a + 1; b < states->size(); ++b) {
        ObjectState &sa = (*states)[a], &sb = (*states)[b];
        if (!sa.refinable || !sb.refinable) continue;
        // Only pairs that could touch within the bounds get a term.
        const double dx = sa.p[kX] - sb.p[kX], dz = sa.p[kZ] - sb.p[kZ];
        if (std::hypot(dx, dz) > 8) continue;
        // Boxes that cover the same image region are hypotheses of one object, not two
        // objects that must not overlap.
        if (Iou2D(input.detections[sa.index].object.box, input.detections[sb.index].object.box) >
            0.5) {
          continue;
        }
        problem_->AddResidualBlock(
            new ceres::AutoDiffCostFunction<OverlapResidual, 1, 7, 7>(
                new OverlapResidual{o_.term(RefineTerm::kOverlap).sigma}),
            nullptr, sa.p, sb.p);
      }
    }
  }

 private:
  ObjectState MakeState(const Detection& d, int frame, int index) const {
    ObjectState s;
    s.frame = frame, s.index = index;
    const Box3D& b = d.object.box3d;
    s.p[kX] = b.x, s.p[kY] = b.y, s.p[kZ] = b.z;
    s.p[kYaw] = b.ry;
    s.refinable = Finite(b) && b.h > 0 && b.w > 0 && b.l > 0 && b.z >= kMinDepth &&
                  priors_.Dimensions(d.object.type) != nullptr;
    if (s.refinable) {
      s.p[kLogH] = std::log(b.h), s.p[kLogW] = std::log(b.w), s.p[kLogL] = std::log(b.l);
    }
    return s;
  }

  void AddObject(const RefineInput& input, const Detection& d, double* plane, ObjectState* s) {
    const Box3D& b = d.object.box3d;
    const Box2D& box = d.object.box;
    if (o_.enabled(RefineTerm::kBox2D)) AddBox2D(input, b, box, s);
    if (o_.enabled(RefineTerm::kCentre)) {
      const auto uv = ProjectPoint(input.P2, Eigen::Vector3d(b.x, b.y - b.h / 2, b.z));
      if (uv) {
        Own(s, problem_->AddResidualBlock(
                   new ceres::AutoDiffCostFunction<CentreResidual, 2, 7>(new CentreResidual{
                       input.P2, (*uv)(0), (*uv)(1), o_.term(RefineTerm::kCentre).sigma}),
                   MakeLoss(o_), s->p));
      }
    }
    if (o_.enabled(RefineTerm::kDepth)) AddDepth(d, s);
    if (o_.enabled(RefineTerm::kDims)) {
      const DimensionPrior& prior = *priors_.Dimensions(d.object.type);
      auto* r = new DimensionResidual;
      for (int j = 0; j < 3; ++j) {
        r->detection_log[j] = s->p[kLogH + j];
        r->class_mean_log[j] = prior.mean_log[j];
        r->class_std_log[j] = std::max(prior.std_log[j], 1e-3);
      }
      r->detection_sigma = o_.term(RefineTerm::kDims).sigma;
      Own(s, problem_->AddResidualBlock(new ceres::AutoDiffCostFunction<DimensionResidual, 6, 7>(r),
                                        nullptr, s->p));
    }
    if (o_.enabled(RefineTerm::kYaw)) {
      Own(s, problem_->AddResidualBlock(
                 new ceres::AutoDiffCostFunction<YawResidual, 1, 7>(
                     new YawResidual{b.ry, o_.term(RefineTerm::kYaw).sigma}),
                 nullptr, s->p));
    }
    if (o_.enabled(RefineTerm::kGround)) {
      Own(s, problem_->AddResidualBlock(
                 new ceres::AutoDiffCostFunction<GroundContactResidual, 1, 7, 3>(
                     new GroundContactResidual{o_.term(RefineTerm::kGround).sigma}),
                 MakeLoss(o_), s->p, plane));
    }
    SetBounds(b, s);
  }

  void AddBox2D(const RefineInput& input, const Box3D& b, const Box2D& box, ObjectState* s) {
    // Corners close to or behind the camera project badly: no box term for such objects.
    const auto corners = BoxCorners(b);
    for (int k = 0; k < 8; ++k) {
      if (corners(2, k) < kMinCornerDepth) return;
    }
    const double bw = box.x2 - box.x1, bh = box.y2 - box.y1;
    if (!(bw > 1 && bh > 1)) return;
    auto* r = new Box2DResidual;
    r->P = input.P2;
    const double cu = 0.5 * (box.x1 + box.x2), cv = 0.5 * (box.y1 + box.y2);
    const double half_w = 0.5 * bw * priors_.box_width_ratio;
    const double half_h = 0.5 * bh * priors_.box_height_ratio;
    r->expected = {cu - half_w, cv - half_h, cu + half_w, cv + half_h};
    const double base = o_.term(RefineTerm::kBox2D).sigma;
    const double su = base + o_.box_sigma_relative * bw, sv = base + o_.box_sigma_relative * bh;
    const double m = o_.border_margin_px;
    r->sigma = {box.x1 <= m ? 0 : su, box.y1 <= m ? 0 : sv,
                box.x2 >= input.width - 1 - m ? 0 : su, box.y2 >= input.height - 1 - m ? 0 : sv};
    if (r->sigma[0] == 0 && r->sigma[1] == 0 && r->sigma[2] == 0 && r->sigma[3] == 0) {
      delete r;
      return;
    }
    Own(s, problem_->AddResidualBlock(
               new ceres::AutoDiffCostFunction<Box2DResidual, 4, 7>(r), MakeLoss(o_), s->p));
  }

  void AddDepth(const Detection& d, ObjectState* s) {
    const double scale = o_.term(RefineTerm::kDepth).sigma;
    if (o_.use_depth_samples && d.samples) {
      std::vector<DepthMixtureCost::Component> components;
      for (int k = 0; k < kNumDepthSamples; ++k) {
        components.push_back({d.samples->depth[k],
                              std::max(o_.min_depth_sigma, scale * d.samples->sigma[k]),
                              d.samples->selection[k]});
      }
      Own(s, problem_->AddResidualBlock(new DepthMixtureCost(std::move(components)), MakeLoss(o_),
                                        s->p));
      return;
    }
    const double z = d.object.box3d.z;
    const double sigma =
        d.depth_sigma > 0 ? d.depth_sigma : o_.depth_sigma_scale * o_.depth_model.Sigma(z);
    Own(s, problem_->AddResidualBlock(
               new ceres::AutoDiffCostFunction<DepthResidual, 1, 7>(
                   new DepthResidual{z, std::max(o_.min_depth_sigma, scale * sigma)}),
               MakeLoss(o_), s->p));
  }

  void SetBounds(const Box3D& b, ObjectState* s) {
    if (!problem_->HasParameterBlock(s->p)) return;
    auto bound = [&](int i, double lo, double hi) {
      problem_->SetParameterLowerBound(s->p, i, lo);
      problem_->SetParameterUpperBound(s->p, i, hi);
    };
    const double dz = o_.max_depth_change_relative * b.z;
    bound(kX, b.x - o_.max_lateral_change, b.x + o_.max_lateral_change);
    bound(kY, b.y - o_.max_lateral_change, b.y + o_.max_lateral_change);
    bound(kZ, std::max(kMinDepth, b.z - dz), b.z + dz);
    bound(kYaw, b.ry - o_.max_yaw_change, b.ry + o_.max_yaw_change);
    for (int j = kLogH; j <= kLogL; ++j) {
      bound(j, s->p[j] - o_.max_log_dim_change, s->p[j] + o_.max_log_dim_change);
    }
  }

  static void Own(ObjectState* s, ceres::ResidualBlockId id) { s->own_blocks.push_back(id); }

  const RefineOptions& o_;
  const ObjectPriors& priors_;
  ceres::Problem* problem_;
};

}  // namespace

const char* ObjectOutcomeName(ObjectOutcome outcome) {
  switch (outcome) {
    case ObjectOutcome::kRefined: return "refined";
    case ObjectOutcome::kNotRefinable: return "not_refinable";
    case ObjectOutcome::kKeptCostRose: return "kept_cost_rose";
    case ObjectOutcome::kKeptNoConvergence: return "kept_no_convergence";
    case ObjectOutcome::kKeptNotFinite: return "kept_not_finite";
  }
  return "?";
}

int RefineSummary::Count(ObjectOutcome outcome) const {
  int n = 0;
  for (const ObjectSummary& o : objects) n += o.outcome == outcome;
  return n;
}

std::string RefineSummary::BriefReport() const {
  return fmt::format("{} objects: {} refined, kept as given: {} not refinable, {} cost rose, {} not converged, {} not finite",
                     objects.size(), Count(ObjectOutcome::kRefined), Count(ObjectOutcome::kNotRefinable),
                     Count(ObjectOutcome::kKeptCostRose), Count(ObjectOutcome::kKeptNoConvergence),
                     Count(ObjectOutcome::kKeptNotFinite));
}

Refiner::Refiner(RefineOptions options, ObjectPriors priors)
    : options_(std::move(options)), priors_(std::move(priors)) {
  const std::string problem = options_.Validate();
  if (!problem.empty()) throw Error("refine options: " + problem);
}

std::vector<Detection> Refiner::RefineImage(const RefineInput& input, RefineSummary* summary) const {
  return Solve({&input}, false, summary).front();
}

std::vector<std::vector<Detection>> Refiner::RefineSequence(const std::vector<RefineInput>& inputs,
                                                            RefineSummary* summary) const {
  std::vector<const RefineInput*> frames;
  for (const RefineInput& input : inputs) frames.push_back(&input);
  return Solve(frames, true, summary);
}

std::vector<std::vector<Detection>> Refiner::RefineImages(
    const std::vector<RefineInput>& inputs, std::vector<RefineSummary>* summaries) const {
  std::vector<std::vector<Detection>> out(inputs.size());
  std::vector<RefineSummary> local(inputs.size());
  ParallelFor(static_cast<int>(inputs.size()), options_.num_threads,
              [&](int i) { out[i] = Solve({&inputs[i]}, false, &local[i]).front(); });
  if (summaries) *summaries = std::move(local);
  return out;
}

std::vector<std::vector<Detection>> Refiner::Solve(const std::vector<const RefineInput*>& inputs,
                                                   bool sparse, RefineSummary* summary) const {
  const auto start = std::chrono::steady_clock::now();
  ceres::Problem problem;
  const GroundPlane& mean = priors_.ground_mean;
  double plane[3] = {mean.a, mean.b, mean.c};
  std::deque<ObjectState> states;  // stable addresses: Ceres holds pointers into them
  ProblemBuilder builder(options_, priors_, &problem);
  for (size_t f = 0; f < inputs.size(); ++f) {
    builder.AddFrame(*inputs[f], static_cast<int>(f), plane, &states);
  }
  if (problem.HasParameterBlock(plane)) {
    const GroundPlane& sd = priors_.ground_std;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GroundPriorResidual, 3, 3>(
                                 new GroundPriorResidual{{mean.a, mean.b, mean.c}, {sd.a, sd.b, sd.c}}),
                             nullptr, plane);
  }
  std::vector<double> initial_costs(states.size(), 0);
  for (size_t i = 0; i < states.size(); ++i) {
    if (states[i].refinable) initial_costs[i] = OwnCost(problem, states[i]);
  }

  ceres::Solver::Summary solver_summary;
  if (problem.NumResidualBlocks() > 0) {
    ceres::Solver::Options so;
    // Objects touch each other only through the plane and overlap pairs: block sparse.
    so.linear_solver_type = sparse ? ceres::SPARSE_SCHUR : ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    so.max_num_iterations = options_.max_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solve(so, &problem, &solver_summary);
  }
  const bool converged = solver_summary.termination_type == ceres::CONVERGENCE;

  std::vector<std::vector<Detection>> out;
  for (const RefineInput* input : inputs) out.push_back(input->detections);
  RefineSummary s;
  s.termination = problem.NumResidualBlocks() > 0
                      ? ceres::TerminationTypeToString(solver_summary.termination_type)
                      : "empty";
  s.iterations = static_cast<int>(solver_summary.iterations.size());
  s.initial_cost = solver_summary.initial_cost;
  s.final_cost = solver_summary.final_cost;
  s.ground = {plane[0], plane[1], plane[2]};
  for (size_t i = 0; i < states.size(); ++i) {
    const ObjectState& st = states[i];
    ObjectSummary os;
    if (st.refinable) {
      Detection& d = out[st.frame][st.index];
      const Box3D refined = BoxFromState(st), before = d.object.box3d;
      os.initial_cost = initial_costs[i];
      os.final_cost = OwnCost(problem, st);
      if (!converged) {
        os.outcome = ObjectOutcome::kKeptNoConvergence;
      } else if (!Finite(refined) || !std::isfinite(os.final_cost)) {
        os.outcome = ObjectOutcome::kKeptNotFinite;
      } else if (os.final_cost > os.initial_cost) {
        os.outcome = ObjectOutcome::kKeptCostRose;
      } else {
        os.outcome = ObjectOutcome::kRefined;
        d.object.box3d = refined;
        d.object.alpha = AlphaFromRotationY(refined.ry, refined.x, refined.z);
        d.depth = refined.z;
        os.depth_change = refined.z - before.z;
        os.location_change = std::sqrt((refined.x - before.x) * (refined.x - before.x) +
                                       (refined.y - before.y) * (refined.y - before.y) +
                                       (refined.z - before.z) * (refined.z - before.z));
        os.yaw_change = refined.ry - before.ry;
      }
    }
    s.objects.push_back(os);
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary) *summary = std::move(s);
  return out;
}

}  // namespace monolss::geometry
