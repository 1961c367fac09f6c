#include "monolss/nn/train/internal/train_batch.h"

#include <cstring>

#include "monolss/core/error.h"

namespace monolss::train {
namespace {

template <typename T, size_t N>
torch::Tensor SlotTensor(const std::vector<TrainFrame>& frames,
                         std::vector<std::array<T, N>> FrameTargets::*field, torch::Dtype dtype) {
  const int64_t b = frames.size(), k = frames[0].targets.max_objects;
  torch::Tensor t = torch::empty({b, k, static_cast<int64_t>(N)}, dtype);
  for (int64_t i = 0; i < b; ++i) {
    std::memcpy(static_cast<char*>(t.data_ptr()) + i * k * N * sizeof(T),
                (frames[i].targets.*field).data(), k * N * sizeof(T));
  }
  return t;
}

template <typename T>
torch::Tensor ScalarSlots(const std::vector<TrainFrame>& frames, std::vector<T> FrameTargets::*field,
                          torch::Dtype dtype) {
  const int64_t b = frames.size(), k = frames[0].targets.max_objects;
  torch::Tensor t = torch::empty({b, k}, dtype);
  for (int64_t i = 0; i < b; ++i) {
    std::memcpy(static_cast<char*>(t.data_ptr()) + i * k * sizeof(T), (frames[i].targets.*field).data(),
                k * sizeof(T));
  }
  return t;
}

}  // namespace

int64_t TrainBatch::NumObjects() const { return mask_2d.sum().item<int64_t>(); }

TrainBatch Collate(const std::vector<TrainFrame>& frames) {
  if (frames.empty()) throw Error("collate: no frames");
  const TrainFrame& first = frames[0];
  const int64_t b = frames.size(), h = first.rgb_u8.rows, w = first.rgb_u8.cols;
  const FrameTargets& t0 = first.targets;
  TrainBatch batch;
  batch.input = torch::empty({b, 3, h, w});
  batch.calibs = torch::empty({b, 3, 4});
  batch.coord_ranges = torch::empty({b, 2, 2});
  batch.heatmap = torch::empty({b, kNumClasses, t0.height, t0.width});
  for (int64_t i = 0; i < b; ++i) {
    const TrainFrame& f = frames[i];
    if (f.rgb_u8.rows != h || f.rgb_u8.cols != w || f.targets.width != t0.width ||
        f.targets.height != t0.height || f.targets.max_objects != t0.max_objects) {
      throw Error("collate: frame " + f.id + " differs in size from frame " + first.id);
    }
    std::memcpy(batch.input[i].data_ptr<float>(), f.chw.data(), f.chw.size() * sizeof(float));
    std::memcpy(batch.heatmap[i].data_ptr<float>(), f.targets.heatmap.data(),
                f.targets.heatmap.size() * sizeof(float));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) batch.calibs[i][r][c] = static_cast<float>(f.p2(r, c));
    const auto& cr = f.coord_range;
    batch.coord_ranges[i] = torch::tensor({{cr[0], cr[1]}, {cr[2], cr[3]}});
  }
  batch.size_2d = SlotTensor(frames, &FrameTargets::size_2d, torch::kFloat32);
  batch.offset_2d = SlotTensor(frames, &FrameTargets::offset_2d, torch::kFloat32);
  batch.offset_3d = SlotTensor(frames, &FrameTargets::offset_3d, torch::kFloat32);
  batch.size_3d = SlotTensor(frames, &FrameTargets::size_3d, torch::kFloat32);
  batch.depth = ScalarSlots(frames, &FrameTargets::depth, torch::kFloat32).unsqueeze(2);
  batch.heading_res = ScalarSlots(frames, &FrameTargets::heading_res, torch::kFloat32).unsqueeze(2);
  batch.heading_bin = ScalarSlots(frames, &FrameTargets::heading_bin, torch::kInt64).unsqueeze(2);
  batch.indices = ScalarSlots(frames, &FrameTargets::indices, torch::kInt64);
  batch.cls_ids = ScalarSlots(frames, &FrameTargets::cls_ids, torch::kInt64);
  batch.mask_2d = ScalarSlots(frames, &FrameTargets::mask_2d, torch::kUInt8);
  batch.vis_depth = batch.depth.unsqueeze(3).expand({b, t0.max_objects, 7, 7}).contiguous();
  return batch;
}

TrainOutputs ForwardTrain(MonoLssNetImpl& net, const TrainBatch& batch) {
  TrainOutputs out;
  out.dense = net.ForwardDense(batch.input);
  // BatchNorm in train mode cannot run on zero RoIs; such a batch trains the 2D part only.
  if (batch.NumObjects() == 0) return out;
  out.has_rois = true;
  out.rois = RoiStage(net, out.dense.feature, BoxHeadsAt(out.dense, batch.indices), batch.indices,
                      batch.cls_ids, batch.calibs, batch.coord_ranges, batch.mask_2d);
  return out;
}

}  // namespace monolss::train
