#include "monolss/nn/train/internal/decode.h"

#include <algorithm>
#include <cmath>

#include "monolss/nn/train/internal/roi_align.h"

namespace monolss::train {

torch::Tensor GatherAtCells(const torch::Tensor& map, const torch::Tensor& inds) {
  const torch::Tensor flat = map.permute({0, 2, 3, 1}).contiguous().view({map.size(0), -1, map.size(1)});
  return flat.gather(1, inds.unsqueeze(2).expand({inds.size(0), inds.size(1), map.size(1)}));
}

Peaks TopKPeaks(const torch::Tensor& heatmap_logits, int k) {
  torch::Tensor heat = torch::clamp(heatmap_logits.sigmoid(), 1e-4, 1 - 1e-4);
  const torch::Tensor peaks = torch::max_pool2d(heat, {3, 3}, {1, 1}, {1, 1});
  heat = heat * (peaks == heat).to(heat.dtype());
  const int64_t batch = heat.size(0), classes = heat.size(1), height = heat.size(2),
                width = heat.size(3);
  auto [class_scores, class_inds] = torch::topk(heat.view({batch, classes, -1}), k);
  class_inds = class_inds % (height * width);
  const torch::Tensor ys = (class_inds / width).to(torch::kInt32).to(torch::kFloat32);
  const torch::Tensor xs = (class_inds % width).to(torch::kInt32).to(torch::kFloat32);
  auto [scores, order] = torch::topk(class_scores.view({batch, -1}), k);
  Peaks p;
  p.scores = scores;
  p.cls_ids = (order / k).to(torch::kInt32);
  p.inds = class_inds.view({batch, -1}).gather(1, order);
  p.ys = ys.view({batch, -1}).gather(1, order);
  p.xs = xs.view({batch, -1}).gather(1, order);
  return p;
}

namespace {

// project2rect at depth 1 for each RoI's calibration.
void BackProject(const torch::Tensor& calib, const torch::Tensor& u, const torch::Tensor& v,
                 torch::Tensor* x, torch::Tensor* y) {
  const torch::Tensor cu = calib.select(1, 0).select(1, 2), cv = calib.select(1, 1).select(1, 2);
  const torch::Tensor fu = calib.select(1, 0).select(1, 0), fv = calib.select(1, 1).select(1, 1);
  const torch::Tensor bx = calib.select(1, 0).select(1, 3) / (-fu);
  const torch::Tensor by = calib.select(1, 1).select(1, 3) / (-fv);
  // The official code multiplies by the depth, 1 here: exact, so left out.
  *x = (u - cu) / fu + bx;
  *y = (v - cv) / fv + by;
}

}  // namespace

BoxesAtPeaks BoxHeadsAt(const DenseOutputs& dense, const torch::Tensor& inds) {
  return {GatherAtCells(dense.offset_2d, inds), GatherAtCells(dense.size_2d, inds)};
}

RoiOutputs RoiStage(MonoLssNetImpl& net, const torch::Tensor& feature, const BoxesAtPeaks& boxes,
                    const torch::Tensor& inds, const torch::Tensor& cls_ids,
                    const torch::Tensor& calibs, const torch::Tensor& coord_ranges,
                    const torch::Tensor& mask) {
  const int64_t batch = feature.size(0), height = feature.size(2), width = feature.size(3);
  const auto opts = feature.options();
  // Per-peak boxes: cell + offset -/+ size / 2, with the batch index as column 0.
  const torch::Tensor cell = torch::stack({inds.remainder(width), inds.div(width, "floor")}, 2).to(opts.dtype());
  const torch::Tensor centre = cell + boxes.offset;
  const torch::Tensor batch_index =
      torch::arange(batch, opts).view({batch, 1, 1}).expand({batch, inds.size(1), 1});

  RoiOutputs r;
  r.boxes = torch::cat({batch_index, centre - boxes.size / 2, centre + boxes.size / 2}, 2).view({-1, 5});
  torch::Tensor classes = cls_ids.reshape({-1});
  if (mask.defined()) {
    const torch::Tensor keep = mask.reshape({-1}).to(torch::kBool).nonzero().squeeze(1);
    r.boxes = r.boxes.index_select(0, keep);
    classes = classes.index_select(0, keep);
  }
  const int64_t n = r.boxes.size(0);
  const torch::Tensor pooled = RoiAlign(feature, r.boxes, 7);

  // Boxes in original-image pixels through the coordinate range of each RoI's image.
  const torch::Tensor b = r.boxes.select(1, 0).to(torch::kLong);
  const torch::Tensor range = coord_ranges.index_select(0, b);
  const torch::Tensor x0 = range.select(1, 0).select(1, 0), y0 = range.select(1, 0).select(1, 1);
  const torch::Tensor dx = range.select(1, 1).select(1, 0) - x0;
  const torch::Tensor dy = range.select(1, 1).select(1, 1) - y0;
  const torch::Tensor u1 = r.boxes.select(1, 1) / width * dx + x0;
  const torch::Tensor v1 = r.boxes.select(1, 2) / height * dy + y0;
  const torch::Tensor u2 = r.boxes.select(1, 3) / width * dx + x0;
  const torch::Tensor v2 = r.boxes.select(1, 4) / height * dy + y0;
  const torch::Tensor calib = calibs.index_select(0, b);
  torch::Tensor X1, Y1, X2, Y2;
  BackProject(calib, u1, v1, &X1, &Y1);
  BackProject(calib, u2, v2, &X2, &Y2);
  std::vector<torch::Tensor> xs, ys;
  for (int i = 0; i < 7; ++i) {
    xs.push_back((X1 + i * (X2 - X1) / 6).unsqueeze(1));
    ys.push_back((Y1 + i * (Y2 - Y1) / 6).unsqueeze(1));
  }
  const torch::Tensor x_map = torch::cat(xs, 1).unsqueeze(1).repeat({1, 7, 1}).unsqueeze(1);
  const torch::Tensor y_map = torch::cat(ys, 1).unsqueeze(2).repeat({1, 1, 7}).unsqueeze(1);
  torch::Tensor one_hot = torch::zeros({n, 3}, opts);
  one_hot.index_put_({torch::arange(n), classes.to(torch::kLong)}, 1.0);
  r.feature = torch::cat({pooled, x_map, y_map, one_hot.view({n, 3, 1, 1}).repeat({1, 1, 7, 7})}, 1);

  r.heads = net.ForwardRoiHeads(r.feature);
  r.scale_depth = torch::clamp((r.boxes.select(1, 4) - r.boxes.select(1, 2)) * 4, 1.0) /
                  torch::clamp(v2 - v1, 1.0);
  r.vis_depth = (-r.heads.vis_depth_raw.squeeze(1)).exp() * r.scale_depth.view({n, 1, 1});
  return r;
}

torch::Tensor ExtractDets(const Peaks& peaks, const BoxesAtPeaks& boxes, const RoiOutputs& rois, int k) {
  const int64_t batch = peaks.scores.size(0);
  const torch::Tensor depth = rois.vis_depth.view({batch, k, 49});
  const torch::Tensor uncer = rois.heads.vis_depth_uncer.view({batch, k, 49});
  const torch::Tensor prob = (-(0.5 * uncer).exp()).exp();
  const torch::Tensor conf = (prob.pow(2).sum(-1) / prob.sum(-1)).unsqueeze(2);
  const torch::Tensor att = rois.heads.attention.view({batch, k, 49});
  const torch::Tensor picked = depth.view({-1, 49})
                                   .gather(1, att.argmax(-1).view({-1, 1}))
                                   .view({batch, k, 1});
  const torch::Tensor& off2d = boxes.offset;
  const torch::Tensor& sz2d = boxes.size;
  const torch::Tensor off3d = rois.heads.offset_3d.view({batch, k, 2});
  const torch::Tensor xs = peaks.xs.view({batch, k, 1}), ys = peaks.ys.view({batch, k, 1});
  return torch::cat({peaks.cls_ids.view({batch, k, 1}).to(torch::kFloat32),
                     peaks.scores.view({batch, k, 1}), xs + off2d.slice(2, 0, 1),
                     ys + off2d.slice(2, 1, 2), sz2d, rois.heads.heading.view({batch, k, 24}),
                     rois.heads.size_3d.view({batch, k, 3}), xs + off3d.slice(2, 0, 1),
                     ys + off3d.slice(2, 1, 2), picked, conf},
                    2);
}

std::vector<std::pair<int, detect::DecodedBox>> DecodeDetections(
    const torch::Tensor& dets_one_image, const torch::Tensor& p2, double ratio_x, double ratio_y,
    double threshold, const std::array<std::array<double, 3>, 3>& mean_sizes) {
  const torch::Tensor dets = dets_one_image.to(torch::kFloat32).contiguous();
  const torch::Tensor P = p2.to(torch::kFloat32).contiguous();
  std::array<float, 12> camera;
  std::copy_n(P.data_ptr<float>(), 12, camera.begin());
  std::vector<std::pair<int, detect::DecodedBox>> out;
  for (int64_t j = 0; j < dets.size(0); ++j) {
    detect::DetRow row;
    std::copy_n(dets.data_ptr<float>() + j * dets.size(1), row.size(), row.begin());
    if (const auto box = detect::DecodeDetRow(row, camera, ratio_x, ratio_y, threshold, mean_sizes)) {
      out.emplace_back(static_cast<int>(j), *box);
    }
  }
  return out;
}

}  // namespace monolss::train
