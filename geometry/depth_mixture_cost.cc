#include <algorithm>
#include <cmath>
#include <limits>

#include "monolss/core/error.h"
#include "monolss/geometry/internal/refine_costs.h"

namespace monolss::geometry {

DepthMixtureCost::DepthMixtureCost(std::vector<Component> components) {
  for (const Component& c : components) {
    if (!(std::isfinite(c.mean) && std::isfinite(c.sigma) && std::isfinite(c.weight)) ||
        !(c.sigma > 0)) {
      throw Error("depth mixture: every component needs a finite mean, weight and sigma > 0");
    }
    if (c.weight > 0) components_.push_back(c);
  }
  if (components_.empty()) throw Error("depth mixture: no component has a positive weight");
  double total = 0;
  for (const Component& c : components_) total += c.weight;
  for (Component& c : components_) c.weight /= total;
  // The mode: the best component mean, polished by Newton steps on the negative log-likelihood.
  double best = std::numeric_limits<double>::infinity();
  for (const Component& c : components_) {
    const double nll = NegLogLikelihood(c.mean);
    if (nll < best) best = nll, mode_ = c.mean;
  }
  for (int i = 0; i < 20; ++i) {
    double d1 = 0, d2 = 0;
    NegLogLikelihood(mode_, &d1, &d2);
    if (!(d2 > 0)) break;
    const double step = d1 / d2;
    const double next = mode_ - step;
    if (!(NegLogLikelihood(next) <= NegLogLikelihood(mode_))) break;
    mode_ = next;
    if (std::abs(step) < 1e-10) break;
  }
  min_nll_ = NegLogLikelihood(mode_);
}

double DepthMixtureCost::NegLogLikelihood(double z, double* first, double* second) const {
  // log-sum-exp over the components for stability far from all of them.
  double max_log = -std::numeric_limits<double>::infinity();
  thread_local std::vector<double> logs;
  logs.resize(components_.size());
  for (size_t k = 0; k < components_.size(); ++k) {
    const Component& c = components_[k];
    const double e = (z - c.mean) / c.sigma;
    logs[k] = std::log(c.weight) - std::log(c.sigma) - 0.5 * e * e;
    max_log = std::max(max_log, logs[k]);
  }
  double sum = 0, d1 = 0, d2 = 0;
  for (size_t k = 0; k < components_.size(); ++k) {
    const Component& c = components_[k];
    const double p = std::exp(logs[k] - max_log);
    const double g = (z - c.mean) / (c.sigma * c.sigma);  // -d log N / dz
    sum += p;
    d1 += p * g;
    d2 += p * (1 / (c.sigma * c.sigma) - g * g);
  }
  // nll = -log sum; nll' = sum(p g) / sum; nll'' = sum(p (1/s^2 - g^2)) / sum + nll'^2.
  const double nll = -(max_log + std::log(sum));
  if (first) *first = d1 / sum;
  if (second) *second = d2 / sum + (d1 / sum) * (d1 / sum);
  return nll;
}

bool DepthMixtureCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const double z = parameters[0][kZ];
  double d1 = 0, d2 = 0;
  const double excess = std::max(0.0, NegLogLikelihood(z, &d1, &d2) - min_nll_);
  const double r = std::sqrt(2 * excess);
  // The branch of the square root follows the side of the mode, so r is smooth through it.
  residuals[0] = z >= mode_ ? r : -r;
  if (!std::isfinite(residuals[0])) return false;
  if (jacobians && jacobians[0]) {
    // dr/dz = nll' / r; at the mode the limit is sqrt(nll'').
    const double slope = r > 1e-8 ? d1 / residuals[0] : std::sqrt(std::max(d2, 0.0));
    std::fill(jacobians[0], jacobians[0] + kObjectParameters, 0.0);
    jacobians[0][kZ] = slope;
  }
  return true;
}

}  // namespace monolss::geometry
