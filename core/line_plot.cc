#include "monolss/core/png_encoder.h"
#include "monolss/core/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"

namespace monolss {
namespace {

constexpr int kWidth = 800, kHeight = 500, kLeft = 80, kRight = 170, kTop = 40, kBottom = 50;

}  // namespace

void WriteLinePlot(const std::string& path, const std::string& title, const std::string& x_label,
                   const std::vector<PlotSeries>& series, bool log_y) {
  const auto value = [&](double y) { return log_y ? std::log10(y) : y; };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const PlotSeries& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || (log_y && s.y[i] <= 0)) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, value(s.y[i]));
      y1 = std::max(y1, value(s.y[i]));
    }
  }
  if (x0 > x1) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) y1 = y0 + 1;
  const auto pixel = [&](double x, double y) {
    return cv::Point(static_cast<int>(kLeft + (x - x0) / (x1 - x0) * (kWidth - kLeft - kRight) + 0.5),
                     static_cast<int>(kTop + (y1 - y) / (y1 - y0) * (kHeight - kTop - kBottom) + 0.5));
  };
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  char label[32];
  for (int k = 0; k <= 5; ++k) {
    const double xv = x0 + (x1 - x0) * k / 5, yv = y0 + (y1 - y0) * k / 5;
    cv::line(image, pixel(xv, y0), pixel(xv, y1), grid, 1);
    cv::line(image, pixel(x0, yv), pixel(x1, yv), grid, 1);
    std::snprintf(label, sizeof(label), "%.4g", xv);
    cv::putText(image, label, pixel(xv, y0) + cv::Point(-12, 20), font, 0.4, black, 1, cv::LINE_AA);
    std::snprintf(label, sizeof(label), "%.3g", log_y ? std::pow(10, yv) : yv);
    cv::putText(image, label, pixel(x0, yv) + cv::Point(-70, 4), font, 0.4, black, 1, cv::LINE_AA);
  }
  cv::putText(image, title, {kLeft, 25}, font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(image, x_label, {(kWidth - kRight) / 2, kHeight - 12}, font, 0.5, black, 1, cv::LINE_AA);
  const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};
  for (size_t s = 0; s < series.size(); ++s) {
    const cv::Scalar colour = colours[s % 8];
    std::vector<cv::Point> points;
    for (size_t i = 0; i < series[s].x.size() && i < series[s].y.size(); ++i) {
      const double y = series[s].y[i];
      if (std::isfinite(y) && !(log_y && y <= 0)) points.push_back(pixel(series[s].x[i], value(y)));
    }
    if (points.size() == 1) cv::circle(image, points[0], 3, colour, -1, cv::LINE_AA);
    if (points.size() > 1) cv::polylines(image, points, false, colour, 2, cv::LINE_AA);
    const cv::Point legend(kWidth - kRight + 15, kTop + 20 * static_cast<int>(s) + 10);
    cv::line(image, legend, legend + cv::Point(20, 0), colour, 2);
    cv::putText(image, series[s].name, legend + cv::Point(26, 4), font, 0.45, black, 1, cv::LINE_AA);
  }
  WriteFileAtomically(path, EncodePng(image));
}

}  // namespace monolss
