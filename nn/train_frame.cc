#include "nn/train_frame.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calibration.h"
#include "core/error.h"
#include "core/kitti_label.h"
#include "nn/preprocess.h"

namespace monolss::nn {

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

TrainFrame LoadTrainFrame(const KittiRoot& root, const std::string& id, const FrameGeometry& g) {
  TrainFrame f;
  f.id = id;
  const std::string image_path = root.ImagePath(id);
  const cv::Mat bgr = cv::imread(image_path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw Error(image_path + ": cannot read the image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  f.image_width = rgb.cols;
  f.image_height = rgb.rows;
  f.p2 = ReadCalibrationFile(root.CalibPath(id)).P2();
  const std::vector<KittiObject> objects = ReadLabelFile(root.LabelPath(id));

  // Without augmentation the crop is the whole image, centred.
  const Preprocessed p = PreprocessForTest(rgb, g.input_width, g.input_height);
  f.rgb_u8 = p.rgb_u8;
  f.chw = p.chw;
  f.coord_range = p.coord_range;
  const std::array<double, 6> affine =
      ForwardAffine(rgb.cols / 2.0, rgb.rows / 2.0, rgb.cols, g.input_width, g.input_height);
  f.targets = EmptyTargets(g.targets);
  EncodeObjects(objects, 0, std::min<int>(objects.size(), g.targets.max_objects), f.p2, affine,
                g.targets, &f.targets);
  return f;
}

}  // namespace monolss::nn
