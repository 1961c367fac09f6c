#include "monolss/core/label_drawing.h"

#include <opencv2/imgproc.hpp>

namespace monolss {
namespace {

cv::Scalar ClassColour(const std::string& type) {
  if (type == "Car") return {0, 220, 0};
  if (type == "Van") return {0, 200, 200};
  if (type == "Truck") return {0, 128, 255};
  if (type == "Pedestrian") return {255, 80, 0};
  if (type == "Cyclist") return {255, 0, 200};
  return {200, 200, 200};
}

}  // namespace

void DrawLabels(const std::vector<KittiObject>& objects, const ProjectionMatrix& P,
                cv::Mat* image, const cv::Scalar* fixed_colour, int thickness) {
  static constexpr int kEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                        {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const KittiObject& o : objects) {
    const cv::Point top_left(cvRound(o.box.x1), cvRound(o.box.y1));
    const cv::Point bottom_right(cvRound(o.box.x2), cvRound(o.box.y2));
    if (o.type == "DontCare") {
      cv::rectangle(*image, top_left, bottom_right, cv::Scalar(160, 160, 160), 1);
      continue;
    }
    const cv::Scalar colour = fixed_colour ? *fixed_colour : ClassColour(o.type);
    if (!fixed_colour) cv::rectangle(*image, top_left, bottom_right, colour * 0.6, 1);
    if (!(o.box3d.z > 0.1 && o.box3d.h > 0)) continue;
    const Eigen::Matrix<double, 3, 8> corners = BoxCorners(o.box3d);
    std::vector<cv::Point> uv(8);
    bool ok = true;
    for (int i = 0; i < 8; ++i) {
      const std::optional<Eigen::Vector2d> p = ProjectPoint(P, corners.col(i));
      if (!p || corners(2, i) < 0.1) ok = false;
      if (p) uv[i] = cv::Point(cvRound(p->x()), cvRound(p->y()));
    }
    if (!ok) continue;
    for (const auto& e : kEdges) {
      cv::line(*image, uv[e[0]], uv[e[1]], colour, thickness, cv::LINE_AA);
    }
    // The front face (+l/2: corners 0, 1, 5, 4) gets a cross.
    cv::line(*image, uv[0], uv[5], colour, thickness, cv::LINE_AA);
    cv::line(*image, uv[1], uv[4], colour, thickness, cv::LINE_AA);
  }
}

cv::Mat DrawRefinementComparison(const cv::Mat& bgr_image, const ProjectionMatrix& P,
                                 const std::vector<KittiObject>& ground_truth,
                                 const std::vector<KittiObject>& before,
                                 const std::vector<KittiObject>& after) {
  const cv::Scalar white(255, 255, 255), red(40, 40, 255), green(0, 220, 0);
  cv::Mat view = bgr_image.clone();
  std::vector<KittiObject> gt;
  for (const KittiObject& o : ground_truth) {
    if (o.type != "DontCare") gt.push_back(o);
  }
  DrawLabels(gt, P, &view, &white, 1);
  DrawLabels(before, P, &view, &red, 1);
  DrawLabels(after, P, &view, &green, 2);
  // Bird's-eye view, x -20..20 m, z 0..60 m, as tall as the image.
  const double x_max = 20, z_max = 60, scale = view.rows / z_max;
  cv::Mat bev(view.rows, static_cast<int>(2 * x_max * scale), CV_8UC3, cv::Scalar(30, 30, 30));
  auto to_px = [&](double x, double z) {
    return cv::Point(cvRound((x + x_max) * scale), cvRound(view.rows - z * scale));
  };
  for (int z = 10; z < z_max; z += 10) {
    cv::line(bev, to_px(-x_max, z), to_px(x_max, z), cv::Scalar(60, 60, 60));
  }
  auto footprints = [&](const std::vector<KittiObject>& objects, const cv::Scalar& colour, int t) {
    for (const KittiObject& o : objects) {
      if (!(o.box3d.l > 0 && o.box3d.w > 0)) continue;
      const Eigen::Matrix<double, 3, 8> c = BoxCorners(o.box3d);
      std::vector<cv::Point> poly;
      for (int i = 0; i < 4; ++i) poly.push_back(to_px(c(0, i), c(2, i)));
      cv::polylines(bev, poly, true, colour, t, cv::LINE_AA);
    }
  };
  footprints(gt, white, 1);
  footprints(before, red, 1);
  footprints(after, green, 1);
  cv::Mat panel;
  cv::hconcat(view, bev, panel);
  cv::putText(panel, "ground truth", cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, white, 1);
  cv::putText(panel, "input", cv::Point(118, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, red, 1);
  cv::putText(panel, "refined", cv::Point(172, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, green, 1);
  return panel;
}

cv::Mat ContactSheet(const std::vector<cv::Mat>& images, int cell_width) {
  if (images.empty()) return {};
  std::vector<cv::Mat> cells;
  int cell_height = 0;
  for (const cv::Mat& image : images) {
    cv::Mat cell;
    const double scale = static_cast<double>(cell_width) / image.cols;
    cv::resize(image, cell, cv::Size(cell_width, cvRound(image.rows * scale)), 0, 0,
               cv::INTER_AREA);
    cell_height = std::max(cell_height, cell.rows);
    cells.push_back(cell);
  }
  const int columns = 2, rows = (static_cast<int>(cells.size()) + 1) / 2, gap = 4;
  cv::Mat sheet(rows * (cell_height + gap), columns * (cell_width + gap), CV_8UC3,
                cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < cells.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    cells[i].copyTo(sheet(cv::Rect(c * (cell_width + gap), r * (cell_height + gap), cells[i].cols,
                                   cells[i].rows)));
  }
  return sheet;
}

}  // namespace monolss
