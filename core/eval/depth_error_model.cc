#include "monolss/core/eval/depth_error_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "monolss/core/atomic_file.h"
#include "monolss/core/iou.h"
#include "monolss/core/png_encoder.h"

namespace monolss::eval {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::vector<MatchedDepth> MatchDepths(const std::vector<EvalFrame>& frames, const std::string& type,
                                      int* num_ground_truth) {
  std::vector<MatchedDepth> matches;
  int ground_truth = 0;
  for (const EvalFrame& frame : frames) {
    std::vector<const KittiObject*> dets;
    for (const KittiObject& d : frame.det)
      if (d.type == type) dets.push_back(&d);
    std::stable_sort(dets.begin(), dets.end(), [](const KittiObject* a, const KittiObject* b) {
      return a->score.value_or(0) > b->score.value_or(0);
    });
    std::vector<char> used(dets.size(), 0);
    for (const KittiObject& g : frame.gt) {
      if (g.type != type) continue;
      ++ground_truth;
      int best = -1;
      double best_iou = 0.5;
      for (size_t j = 0; j < dets.size(); ++j) {
        const double iou = used[j] ? 0 : Iou2D(g.box, dets[j]->box);
        if (iou > best_iou) best_iou = iou, best = static_cast<int>(j);
      }
      if (best < 0) continue;
      used[best] = 1;
      matches.push_back({g.box3d.z, dets[best]->box3d.z});
    }
  }
  if (num_ground_truth) *num_ground_truth = ground_truth;
  return matches;
}

std::vector<DepthMaeBin> DepthMaeByDistance(const std::vector<EvalFrame>& frames,
                                            const std::string& type,
                                            const std::vector<double>& edges) {
  std::vector<DepthMaeBin> bins;
  for (size_t i = 0; i < edges.size(); ++i) {
    const double hi = i + 1 < edges.size() ? edges[i + 1] : std::numeric_limits<double>::infinity();
    bins.push_back({edges[i], hi, 0, 0});
  }
  for (const MatchedDepth& m : MatchDepths(frames, type)) {
    for (DepthMaeBin& bin : bins) {
      if (m.z_gt >= bin.z_lo && m.z_gt < bin.z_hi) {
        ++bin.count;
        bin.mae += std::fabs(m.z_det - m.z_gt);
      }
    }
  }
  for (DepthMaeBin& bin : bins) bin.mae = bin.count ? bin.mae / bin.count : 0;
  return bins;
}

DepthErrorFit FitDepthErrors(const std::vector<EvalFrame>& frames, const std::string& type,
                             double bin_width, int min_count) {
  DepthErrorFit fit;
  fit.model = DepthErrorModel{0, 0, 0};
  std::vector<std::pair<double, double>> samples;  // (z_gt, error)
  for (const MatchedDepth& m : MatchDepths(frames, type, &fit.ground_truth)) {
    samples.emplace_back(m.z_gt, m.z_det - m.z_gt);
  }
  fit.matched = static_cast<int>(samples.size());
  double z_max = 0;
  for (const auto& s : samples) z_max = std::max(z_max, s.first);
  for (double lo = 0; lo < z_max; lo += bin_width) {
    std::vector<double> errors;
    for (const auto& s : samples)
      if (s.first >= lo && s.first < lo + bin_width) errors.push_back(s.second);
    if (static_cast<int>(errors.size()) < min_count) continue;
    DepthErrorBin bin{lo, lo + bin_width, static_cast<int>(errors.size()), Median(errors), 0};
    std::vector<double> deviations;
    for (double e : errors) deviations.push_back(std::fabs(e - bin.median_error));
    bin.robust_sigma = 1.4826 * Median(deviations);
    fit.bins.push_back(bin);
  }
  // Weighted least squares: sigma = a z + b z^2, bias = c z^2.
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  double z4 = 0, z2b = 0;
  for (const DepthErrorBin& bin : fit.bins) {
    const double z = 0.5 * (bin.z_lo + bin.z_hi), w = bin.count;
    const Eigen::Vector2d x(z, z * z);
    A += w * x * x.transpose();
    y += w * x * bin.robust_sigma;
    z4 += w * z * z * z * z;
    z2b += w * z * z * bin.median_error;
  }
  if (fit.bins.size() >= 2) {
    const Eigen::Vector2d ab = A.ldlt().solve(y);
    fit.model.sigma_linear = ab[0];
    fit.model.sigma_quadratic = ab[1];
    fit.model.bias_quadratic = z2b / z4;
  }
  return fit;
}

std::string FormatDepthErrorFit(const DepthErrorFit& fit) {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof(line), "matched %d of %d ground-truth objects (2D IoU > 0.5)\n",
                fit.matched, fit.ground_truth);
  out += line;
  out += "  depth bin    count  median_err  robust_sigma  model_sigma\n";
  for (const DepthErrorBin& b : fit.bins) {
    const double z = 0.5 * (b.z_lo + b.z_hi);
    std::snprintf(line, sizeof(line), "  %4.0f-%-4.0f m %7d %11.3f %13.3f %12.3f\n", b.z_lo, b.z_hi,
                  b.count, b.median_error, b.robust_sigma, fit.model.Sigma(z));
    out += line;
  }
  std::snprintf(line, sizeof(line),
                "sigma(z) = %.6f z + %.7f z^2;  bias(z) = %.7f z^2   (z in metres)\n",
                fit.model.sigma_linear, fit.model.sigma_quadratic, fit.model.bias_quadratic);
  out += line;
  return out;
}

void PlotDepthErrorFit(const DepthErrorFit& fit, const std::string& label,
                       const DepthErrorFit* other, const std::string& other_label,
                       const std::string& path) {
  const int width = 720, height = 480, left = 70, right = 20, top = 40, bottom = 60;
  double z_max = 70, s_max = 1;
  for (const DepthErrorFit* f : {&fit, other}) {
    if (!f) continue;
    for (const DepthErrorBin& b : f->bins) {
      z_max = std::max(z_max, b.z_hi);
      s_max = std::max(s_max, 1.15 * b.robust_sigma);
    }
  }
  s_max = std::ceil(s_max);
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto to_px = [&](double z, double s) {
    return cv::Point(cvRound(left + z / z_max * (width - left - right)),
                     cvRound(top + (1 - s / s_max) * (height - top - bottom)));
  };
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (int k = 0; k <= 7; ++k) {
    const double z = z_max * k / 7;
    cv::line(image, to_px(z, 0), to_px(z, s_max), grid);
    cv::putText(image, std::to_string(static_cast<int>(z)), to_px(z, 0) + cv::Point(-8, 20), font,
                0.4, black, 1, cv::LINE_AA);
  }
  for (int k = 0; k <= static_cast<int>(s_max); ++k) {
    cv::line(image, to_px(0, k), to_px(z_max, k), grid);
    cv::putText(image, std::to_string(k), to_px(0, k) + cv::Point(-20, 4), font, 0.4, black, 1,
                cv::LINE_AA);
  }
  cv::rectangle(image, to_px(0, s_max), to_px(z_max, 0), black);
  cv::putText(image, "Car depth error vs distance: robust sigma of z_det - z_gt (m)", {left, 25},
              font, 0.5, black, 1, cv::LINE_AA);
  cv::putText(image, "ground-truth depth (m)", {width / 2 - 80, height - 15}, font, 0.5, black, 1,
              cv::LINE_AA);
  const auto draw = [&](const DepthErrorFit& f, const cv::Scalar& colour, const std::string& name,
                        int row) {
    for (const DepthErrorBin& b : f.bins) {
      cv::circle(image, to_px(0.5 * (b.z_lo + b.z_hi), b.robust_sigma), 4, colour, -1, cv::LINE_AA);
    }
    std::vector<cv::Point> curve;
    for (double z = 0; z <= z_max; z += 0.5) {
      curve.push_back(to_px(z, std::min(s_max, f.model.Sigma(z))));
    }
    cv::polylines(image, curve, false, colour, 2, cv::LINE_AA);
    const cv::Point at(left + 15, top + 20 + 20 * row);
    cv::circle(image, at, 4, colour, -1, cv::LINE_AA);
    cv::putText(image, name, at + cv::Point(10, 4), font, 0.45, black, 1, cv::LINE_AA);
  };
  draw(fit, cv::Scalar(200, 90, 20), label + " (points: bins, line: fit)", 0);
  if (other) draw(*other, cv::Scalar(30, 30, 210), other_label, 1);
  WriteFileAtomically(path, EncodePngFast(image));
}

}  // namespace monolss::eval
