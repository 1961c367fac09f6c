#include "monolss/nn/train/data/batch_loader.h"

#include <algorithm>
#include <numeric>
#include <random>

#include "monolss/core/parallel.h"

namespace monolss::train {

BatchLoader::BatchLoader(const KittiRoot& root, std::vector<std::string> ids, const FrameGeometry& geometry,
                         const TrainConfig& config, int rank, int world)
    : root_(root), ids_(std::move(ids)), geometry_(geometry), augment_(config.Augmentation()),
      batch_size_(config.batch_size), workers_(config.num_workers), rank_(rank), world_(world) {
  if (augment_.mixup > 0) partners_ = std::make_unique<SplitFrames>(root_, ids_);
}

int BatchLoader::NumBatches() const {
  const size_t global = static_cast<size_t>(batch_size_) * world_;
  return static_cast<int>((ids_.size() + global - 1) / global);
}

void BatchLoader::StartEpoch(uint64_t seed, bool shuffle_and_augment, int first_batch) {
  order_.resize(ids_.size());
  std::iota(order_.begin(), order_.end(), 0);
  seed_ = seed;
  augmenting_ = shuffle_and_augment;
  if (shuffle_and_augment) {
    std::mt19937_64 rng(seed);
    std::shuffle(order_.begin(), order_.end(), rng);
  }
  next_ = first_batch;
  Prefetch();
}

std::vector<TrainFrame> BatchLoader::Next() {
  std::vector<TrainFrame> frames = pending_.get();
  Prefetch();
  return frames;
}

TrainFrame BatchLoader::Load(size_t position) const {
  const std::string& id = ids_[order_[position]];
  AugmentDraw draw;
  if (augmenting_) {
    std::seed_seq seq{seed_, static_cast<uint64_t>(position)};
    std::mt19937_64 rng(seq);
    draw = DrawAugmentation(augment_, rng);
    if (draw.mix) {
      const std::optional<std::string> partner = partners_->FindPartner(id, rng);
      draw.mix = partner.has_value();
      if (partner) draw.partner = *partner;
    }
  }
  return LoadTrainFrame(root_, id, geometry_, draw, augment_.flip_camera);
}

void BatchLoader::Prefetch() {
  if (next_ >= NumBatches()) return;
  const size_t global = static_cast<size_t>(batch_size_) * world_;
  const size_t begin = next_ * global + static_cast<size_t>(rank_) * batch_size_;
  const size_t end = std::min(begin + batch_size_, ids_.size());
  ++next_;
  pending_ = std::async(std::launch::async, [this, begin, end] {
    std::vector<TrainFrame> frames(end > begin ? end - begin : 0);
    ParallelFor(static_cast<int>(frames.size()), workers_, [&](int i) { frames[i] = Load(begin + i); });
    return frames;
  });
}

}  // namespace monolss::train
