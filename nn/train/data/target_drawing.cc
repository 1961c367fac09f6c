#include "monolss/nn/train/data/target_drawing.h"

#include <algorithm>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace monolss::train {

cv::Mat DrawTrainFrame(const TrainFrame& f, int ds) {
  cv::Mat image;
  cv::cvtColor(f.rgb_u8, image, cv::COLOR_RGB2BGR);
  const FrameTargets& t = f.targets;
  // The heatmap (max over classes), upsampled, as a red overlay.
  cv::Mat heat(t.height, t.width, CV_32F, cv::Scalar(0));
  for (int c = 0; c < kNumClasses; ++c) {
    const cv::Mat plane(t.height, t.width, CV_32F, const_cast<float*>(t.heatmap.data()) + c * t.width * t.height);
    heat = cv::max(heat, plane);
  }
  cv::Mat big;
  cv::resize(heat, big, image.size(), 0, 0, cv::INTER_NEAREST);
  for (int y = 0; y < image.rows; ++y) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
    const float* h = big.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) {
      const float a = std::min(1.0f, h[x]) * 0.6f;
      row[x] = cv::Vec3b(static_cast<uchar>(row[x][0] * (1 - a)), static_cast<uchar>(row[x][1] * (1 - a)),
                         static_cast<uchar>(row[x][2] * (1 - a) + 255 * a));
    }
  }
  static const cv::Scalar kColours[kNumClasses] = {{0, 200, 255}, {0, 255, 0}, {255, 160, 0}};
  static const char* kNames[kNumClasses] = {"Ped", "Car", "Cyc"};
  for (int k = 0; k < t.max_objects; ++k) {
    if (!t.mask_2d[k]) continue;
    const int cx = static_cast<int>(t.indices[k] % t.width), cy = static_cast<int>(t.indices[k] / t.width);
    const double u = (cx + t.offset_2d[k][0]) * ds, v = (cy + t.offset_2d[k][1]) * ds;
    const double w = t.size_2d[k][0] * ds, h = t.size_2d[k][1] * ds;
    const cv::Scalar colour = kColours[t.cls_ids[k]];
    cv::rectangle(image, cv::Point2d(u - w / 2, v - h / 2), cv::Point2d(u + w / 2, v + h / 2), colour, 2);
    const cv::Point2d centre_3d((cx + t.offset_3d[k][0]) * ds, (cy + t.offset_3d[k][1]) * ds);
    cv::circle(image, centre_3d, 4, colour, -1, cv::LINE_AA);
    char label[48];
    std::snprintf(label, sizeof(label), "%d %s %.1fm", k, kNames[t.cls_ids[k]], t.depth[k]);
    cv::putText(image, label, cv::Point2d(u - w / 2, v - h / 2 - 4), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1,
                cv::LINE_AA);
  }
  char caption[160];
  const AugmentDraw& a = f.augment;
  std::snprintf(caption, sizeof(caption), "%s  flip %s  crop x%.2f shift %+.2f %+.2f  mix %s", f.id.c_str(),
                a.flip ? "yes" : "no", a.crop_factor, a.shift_x, a.shift_y,
                a.mix ? (a.partner + " l=" + std::to_string(a.lambda).substr(0, 4)).c_str() : "no");
  cv::putText(image, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  return image;
}

}  // namespace monolss::train
