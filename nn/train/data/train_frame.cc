#include "monolss/nn/train/data/train_frame.h"

#include <opencv2/imgproc.hpp>

#include "monolss/core/image_io.h"
#include "monolss/core/calibration.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_label.h"
#include "monolss/nn/detect/preprocess.h"

namespace monolss::train {

std::string FrameGeometry::Validate() const {
  if (input_width <= 0 || input_height <= 0 || input_width % 32 || input_height % 32) {
    return "the input size must be positive multiples of 32";
  }
  if (targets.downsample != 4) return "the network's output stride is 4";
  if (targets.out_width * 4 != input_width || targets.out_height * 4 != input_height) {
    return "the target grid must be the input size / 4";
  }
  if (targets.max_objects < 1 || targets.max_objects > 1000) return "max_objects must be in 1..1000";
  return "";
}

namespace {

struct RawFrame {
  cv::Mat rgb;
  ProjectionMatrix p2;
  std::vector<KittiObject> objects;
};

RawFrame ReadRawFrame(const KittiRoot& root, const std::string& id) {
  RawFrame f;
  const std::string image_path = root.ImagePath(id);
  const cv::Mat bgr = ReadImage(image_path);
  cv::cvtColor(bgr, f.rgb, cv::COLOR_BGR2RGB);
  f.p2 = ReadCalibrationFile(root.CalibPath(id)).P2();
  f.objects = ReadLabelFile(root.LabelPath(id));
  return f;
}

}  // namespace

TrainFrame LoadTrainFrame(const KittiRoot& root, const std::string& id, const FrameGeometry& g,
                          const AugmentDraw& draw, const std::string& flip_camera) {
  TrainFrame f;
  f.id = id;
  f.augment = draw;
  RawFrame main = ReadRawFrame(root, id);
  const int width = main.rgb.cols, height = main.rgb.rows;
  f.image_width = width;
  f.image_height = height;
  const bool exact = flip_camera != "official";
  if (draw.flip) {
    cv::flip(main.rgb, main.rgb, 1);
    main.p2 = exact ? FlipCameraExact(main.p2, width) : FlipCameraOfficial(main.p2, width, height);
    FlipObjects(&main.objects, width, exact);
  }
  std::vector<KittiObject> partner_objects;
  if (draw.mix && !draw.partner.empty()) {
    RawFrame partner = ReadRawFrame(root, draw.partner);
    // The official size check compares the frame with itself; frames of another size are not
    // blended here (on KITTI equal intrinsics come with equal sizes).
    if (partner.rgb.size() == main.rgb.size()) {
      if (draw.flip) {
        cv::flip(partner.rgb, partner.rgb, 1);
        FlipObjects(&partner.objects, width, exact);
      }
      main.rgb = BlendLikePil(main.rgb, partner.rgb, draw.lambda);
      partner_objects = std::move(partner.objects);
    } else {
      f.augment.mix = false;
    }
  }
  f.p2 = main.p2;

  // The crop: centre shifted and size scaled as fractions of the image size (official order).
  const double cx = width / 2.0 + width * draw.shift_x, cy = height / 2.0 + height * draw.shift_y;
  const double crop_w = width * draw.crop_factor, crop_h = height * draw.crop_factor;
  detect::Preprocessed input = detect::PreprocessCrop(main.rgb, cx, cy, crop_w, crop_h, g.input_width, g.input_height);
  f.rgb_u8 = std::move(input.rgb_u8);
  f.chw = std::move(input.chw);
  f.coord_range = input.coord_range;
  const std::array<double, 6> affine = detect::ForwardAffine(cx, cy, crop_w, g.input_width, g.input_height);
  f.targets = EmptyTargets(g.targets);
  const int max_objects = g.targets.max_objects;
  const int first = std::min<int>(main.objects.size(), max_objects);
  EncodeObjects(main.objects, 0, first, f.p2, affine, g.targets, &f.targets);
  // MixUp3D: the partner's objects in the slots after the frame's label lines.
  EncodeObjects(partner_objects, first, max_objects - first, f.p2, affine, g.targets, &f.targets);
  return f;
}

SplitFrames::SplitFrames(const KittiRoot& root, std::vector<std::string> ids) : ids_(std::move(ids)) {
  for (const std::string& id : ids_) {
    const ProjectionMatrix p2 = ReadCalibrationFile(root.CalibPath(id)).P2();
    Info info;
    info.intrinsics = {static_cast<float>(p2(0, 2)), static_cast<float>(p2(1, 2)), static_cast<float>(p2(0, 0)),
                       static_cast<float>(p2(1, 1))};
    info.label_lines = static_cast<int>(ReadLabelFile(root.LabelPath(id)).size());
    info_[id] = info;
  }
}

std::optional<std::string> SplitFrames::FindPartner(const std::string& id, std::mt19937_64& rng, int tries) const {
  const auto self = info_.find(id);
  if (self == info_.end() || ids_.empty()) return std::nullopt;
  std::uniform_int_distribution<size_t> pick(0, ids_.size() - 1);
  for (int t = 0; t < tries; ++t) {
    const std::string& candidate = ids_[pick(rng)];
    if (candidate == id) continue;  // the official search may blend a frame with itself
    const Info& other = info_.at(candidate);
    if (other.intrinsics == self->second.intrinsics && other.label_lines + self->second.label_lines < 50) {
      return candidate;
    }
  }
  return std::nullopt;
}

}  // namespace monolss::train
