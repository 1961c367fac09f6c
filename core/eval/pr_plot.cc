#include "monolss/core/png_encoder.h"
#include "monolss/core/eval/pr_plot.h"

#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"

namespace monolss::eval {
namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr int kLeft = 70, kRight = 20, kTop = 40, kBottom = 60;

cv::Point ToPixel(double recall, double value) {
  const double x = kLeft + recall * (kWidth - kLeft - kRight);
  const double y = kTop + (1 - value) * (kHeight - kTop - kBottom);
  return {static_cast<int>(x + 0.5), static_cast<int>(y + 0.5)};
}

cv::Mat DrawCurves(const std::string& title, const std::string& y_label,
                   const MetricCurves& curve) {
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (int k = 0; k <= 10; ++k) {
    const double t = k / 10.0;
    cv::line(image, ToPixel(t, 0), ToPixel(t, 1), grid, 1);
    cv::line(image, ToPixel(0, t), ToPixel(1, t), grid, 1);
    char label[8];
    std::snprintf(label, sizeof(label), "%.1f", t);
    cv::putText(image, label, ToPixel(t, 0) + cv::Point(-12, 20), font, 0.4, black, 1, cv::LINE_AA);
    cv::putText(image, label, ToPixel(0, t) + cv::Point(-32, 4), font, 0.4, black, 1, cv::LINE_AA);
  }
  cv::rectangle(image, ToPixel(0, 1), ToPixel(1, 0), black, 1);
  cv::putText(image, title, {kLeft, 25}, font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(image, "Recall", {kWidth / 2 - 25, kHeight - 15}, font, 0.5, black, 1, cv::LINE_AA);
  cv::putText(image, y_label, {5, kTop - 8}, font, 0.45, black, 1, cv::LINE_AA);

  static const char* kNames[kNumDifficulties] = {"Easy", "Moderate", "Hard"};
  const cv::Scalar colours[kNumDifficulties] = {{60, 160, 40}, {200, 110, 20}, {40, 40, 210}};
  for (int d = 0; d < kNumDifficulties; ++d) {
    std::vector<cv::Point> points;
    for (int i = 0; i < kNumRecallPoints; ++i) {
      points.push_back(ToPixel(i / (kNumRecallPoints - 1.0), curve.precision[d][i]));
    }
    cv::polylines(image, points, false, colours[d], 2, cv::LINE_AA);
    char legend[64];
    std::snprintf(legend, sizeof(legend), "%s  AP_R40 %.2f", kNames[d], curve.ap_r40[d]);
    const cv::Point at(kWidth - 230, kTop + 25 + 22 * d);
    cv::line(image, at + cv::Point(0, -5), at + cv::Point(25, -5), colours[d], 2, cv::LINE_AA);
    cv::putText(image, legend, at + cv::Point(32, 0), font, 0.45, black, 1, cv::LINE_AA);
  }
  return image;
}

}  // namespace

int WritePrecisionPlots(const EvalResult& result, const std::string& dir) {
  EnsureDirectory(dir);
  static const char* kTitles[kNumCurves] = {"2D detection", "Orientation (AOS)",
                                            "Bird's-eye view", "3D detection"};
  int written = 0;
  for (const ClassEvaluation& ce : result.classes) {
    for (int k = 0; k < kNumCurves; ++k) {
      const MetricCurves& curve = ce.curves[k];
      if (!curve.evaluated) continue;
      const auto kind = static_cast<EvalCurve>(k);
      char title[128];
      std::snprintf(title, sizeof(title), "%s - %s (min overlap %.2f)", ce.spec.name.c_str(),
                    kTitles[k], ce.spec.min_overlap[k == 0 || k == 1 ? 0 : k - 1]);
      const cv::Mat image = DrawCurves(
          title, kind == EvalCurve::kAos ? "Orientation similarity" : "Precision", curve);
      WriteFileAtomically(dir + "/" + ce.spec.name + "_" + CurveName(kind) + ".png", EncodePng(image));
      ++written;
    }
  }
  return written;
}

}  // namespace monolss::eval
