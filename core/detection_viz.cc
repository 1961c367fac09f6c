#include "monolss/core/detection_viz.h"

#include <algorithm>
#include <string>

#include <opencv2/imgproc.hpp>

#include "monolss/core/iou.h"
#include "monolss/core/label_drawing.h"

namespace monolss {
namespace {

constexpr double kBevXMax = 30, kBevZMax = 70;

cv::Mat BirdsEyeView(const std::vector<Detection>& detections, int height) {
  const double scale = height / kBevZMax;
  const int width = static_cast<int>(2 * kBevXMax * scale);
  cv::Mat bev(height, width, CV_8UC3, cv::Scalar(30, 30, 30));
  const auto to_px = [&](double x, double z) {
    return cv::Point(cvRound((x + kBevXMax) * scale), cvRound(height - z * scale));
  };
  for (int z = 10; z < kBevZMax; z += 10) {
    cv::line(bev, to_px(-kBevXMax, z), to_px(kBevXMax, z), cv::Scalar(60, 60, 60));
    cv::putText(bev, std::to_string(z) + " m", to_px(-kBevXMax, z) + cv::Point(3, -3),
                cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  }
  cv::circle(bev, to_px(0, 0), 4, cv::Scalar(255, 255, 255), -1);
  for (size_t i = 0; i < detections.size(); ++i) {
    const Box3D& b = detections[i].object.box3d;
    std::vector<cv::Point> footprint;
    for (const Eigen::Vector2d& c : BevCorners(b)) footprint.push_back(to_px(c.x(), c.y()));
    cv::polylines(bev, footprint, true, cv::Scalar(0, 220, 0), 1, cv::LINE_AA);
    cv::line(bev, footprint[0], footprint[1], cv::Scalar(0, 0, 255), 2, cv::LINE_AA);  // front
    cv::putText(bev, std::to_string(i), to_px(b.x, b.z) + cv::Point(4, 4), cv::FONT_HERSHEY_SIMPLEX,
                0.35, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return bev;
}

cv::Mat SelectionMaps(const std::vector<Detection>& detections, int width) {
  const int cell = 48, gap = 6, per_row = std::max(1, width / (cell + gap));
  const int rows = (static_cast<int>(detections.size()) + per_row - 1) / per_row;
  cv::Mat strip(std::max(1, rows) * (cell + 18), width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < detections.size(); ++i) {
    if (!detections[i].samples) continue;
    const auto& p = detections[i].samples->selection;
    const double top = *std::max_element(p.begin(), p.end());
    cv::Mat map(7, 7, CV_8U);
    for (int k = 0; k < 49; ++k) map.at<uchar>(k / 7, k % 7) = cv::saturate_cast<uchar>(255 * p[k] / top);
    cv::Mat big, colour;
    cv::resize(map, big, cv::Size(cell, cell), 0, 0, cv::INTER_NEAREST);
    cv::applyColorMap(big, colour, cv::COLORMAP_JET);
    const int r = static_cast<int>(i) / per_row, c = static_cast<int>(i) % per_row;
    const cv::Rect at(c * (cell + gap), r * (cell + 18) + 14, cell, cell);
    colour.copyTo(strip(at));
    cv::putText(strip, "#" + std::to_string(i), at.tl() + cv::Point(0, -3), cv::FONT_HERSHEY_SIMPLEX,
                0.35, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return strip;
}

}  // namespace

cv::Mat DrawDetectionPanel(const cv::Mat& bgr_image, const std::vector<Detection>& detections,
                           const Calibration& calib) {
  cv::Mat view = bgr_image.clone();
  std::vector<KittiObject> objects;
  for (const Detection& d : detections) objects.push_back(d.object);
  DrawLabels(objects, calib.P2(), &view);
  for (size_t i = 0; i < objects.size(); ++i) {
    char text[48];
    std::snprintf(text, sizeof(text), "#%zu %.2f", i, objects[i].score.value_or(0));
    cv::putText(view, text, cv::Point(cvRound(objects[i].box.x1), cvRound(objects[i].box.y1) - 3),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  const cv::Mat bev = BirdsEyeView(detections, view.rows);
  cv::Mat top;
  cv::hconcat(view, bev, top);
  const cv::Mat maps = SelectionMaps(detections, top.cols);
  cv::Mat panel;
  cv::vconcat(top, maps, panel);
  return panel;
}

}  // namespace monolss
