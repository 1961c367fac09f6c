#include "monolss/nn/detect/decode.h"

#include <algorithm>
#include <cmath>

namespace monolss::detect {

int AttentionArgmax(const float* attention) {
  int best = 0;
  for (int i = 1; i < 49; ++i) {
    if (attention[i] > attention[best]) best = i;
  }
  return best;
}

DetRow ExtractDetRow(const DetRowInputs& in) {
  DetRow row{};
  float p_sum = 0, p2_sum = 0;
  for (int i = 0; i < 49; ++i) {
    const float p = std::exp(-std::exp(0.5f * in.depth_uncer[i]));
    p_sum += p;
    p2_sum += p * p;
  }
  row[0] = static_cast<float>(in.cls);
  row[1] = in.score;
  row[2] = in.x + in.offset_2d[0];
  row[3] = in.y + in.offset_2d[1];
  row[4] = in.size_2d[0];
  row[5] = in.size_2d[1];
  for (int i = 0; i < 24; ++i) row[6 + i] = in.heading[i];
  for (int i = 0; i < 3; ++i) row[30 + i] = in.size_3d[i];
  row[33] = in.x + in.offset_3d[0];
  row[34] = in.y + in.offset_3d[1];
  row[35] = in.depth[AttentionArgmax(in.attention)];
  row[36] = p2_sum / p_sum;
  return row;
}

std::optional<DecodedBox> DecodeDetRow(const DetRow& d, const std::array<float, 12>& c, double ratio_x,
                                       double ratio_y, double threshold,
                                       const std::array<std::array<double, 3>, 3>& mean_sizes) {
  // The official Calibration holds P2 as float32; numpy promotes to double with the ratios.
  const double cu = c[2], cv = c[6], fu = c[0], fv = c[5];
  const float tx = c[3] / (-c[0]), ty = c[7] / (-c[5]);  // float32 there too
  if (!(d[1] >= threshold)) return std::nullopt;
  DecodedBox box;
  box.cls = static_cast<int>(d[0]);
  if (box.cls < 0 || box.cls > 2) return std::nullopt;
  const double x = d[2] * ratio_x, y = d[3] * ratio_y, w = d[4] * ratio_x, h = d[5] * ratio_y;
  box.x1 = x - w / 2;
  box.y1 = y - h / 2;
  box.x2 = x + w / 2;
  box.y2 = y + h / 2;
  const float depth = d[35];
  box.score = static_cast<float>(d[1] * d[36]);
  // Multibin heading: argmax over 12 bins, its residual; 30-degree bins.
  int bin = 0;
  for (int i = 1; i < 12; ++i) {
    if (d[6 + i] > d[6 + bin]) bin = i;
  }
  double alpha = bin * (2 * M_PI / 12) + d[18 + bin];
  if (alpha > M_PI) alpha -= 2 * M_PI;
  box.alpha = alpha;
  double ry = alpha + std::atan2(x - cu, fu);
  if (ry > M_PI) ry -= 2 * M_PI;
  if (ry < -M_PI) ry += 2 * M_PI;
  box.ry = ry;
  // float32 residual += float64 mean, stored back as float32 (numpy's in-place add).
  const float hf = static_cast<float>(d[30] + mean_sizes[box.cls][0]);
  const float wf = static_cast<float>(d[31] + mean_sizes[box.cls][1]);
  const float lf = static_cast<float>(d[32] + mean_sizes[box.cls][2]);
  if (hf < 0 || wf < 0 || lf < 0) return std::nullopt;
  box.h = hf, box.w = wf, box.l = lf;
  const double u3 = d[33] * ratio_x, v3 = d[34] * ratio_y;
  box.x = (u3 - cu) * depth / fu + tx;
  box.y = (v3 - cv) * depth / fv + ty + box.h / 2;
  box.z = depth;
  return box;
}

Detection ToDetection(const DecodedBox& box, const std::string& type, const float* depth,
                      const float* depth_uncer, const float* attention) {
  Detection d;
  KittiObject& obj = d.object;
  obj.type = type;
  obj.truncated = 0;
  obj.occluded = 0;
  obj.alpha = box.alpha;
  obj.box = Box2D{box.x1, box.y1, box.x2, box.y2};
  obj.box3d = Box3D{box.h, box.w, box.l, box.x, box.y, box.z, box.ry};
  obj.score = box.score;
  DepthSamples s;
  const float max_logit = *std::max_element(attention, attention + 49);
  float sum = 0;
  std::array<float, 49> e;
  for (int i = 0; i < 49; ++i) sum += e[i] = std::exp(attention[i] - max_logit);
  for (int i = 0; i < 49; ++i) {
    s.depth[i] = depth[i];
    s.sigma[i] = std::exp(0.5f * depth_uncer[i]);
    s.selection[i] = e[i] / sum;
  }
  d.depth = box.z;
  d.depth_sigma = s.sigma[AttentionArgmax(attention)];
  d.samples = s;
  return d;
}

}  // namespace monolss::detect
