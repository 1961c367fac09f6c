// Augmentation: flips are involutions and keep labels and camera consistent with the image,
// crops go through the shared affine, and MixUp3D pairs only frames of identical intrinsics from
// the same split, with the union of both frames' targets.
#include <filesystem>
#include <set>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "monolss/core/box3d.h"
#include "monolss/core/calibration.h"
#include "monolss/core/kitti_label.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/synth/synth_dataset.h"
#include "monolss/nn/train/data/augment.h"
#include "monolss/nn/train/data/train_frame.h"
#include "tests/core/test_support.h"

namespace monolss::train {
namespace {

namespace fs = std::filesystem;

ProjectionMatrix KittiP2() {
  ProjectionMatrix p2;
  p2 << 721.5377, 0, 609.5593, 44.85728, 0, 721.5377, 172.854, 0.2163791, 0, 0, 1, 0.002745884;
  return p2;
}

std::vector<KittiObject> SomeObjects() {
  KittiObject car;
  car.type = "Car";
  car.alpha = 1.2;
  car.box = Box2D{614.24, 181.78, 727.31, 284.77};
  car.box3d = Box3D{1.57, 1.73, 4.15, 1.0, 1.75, 13.22, 1.62};
  KittiObject ped = car;
  ped.type = "Pedestrian";
  ped.box = Box2D{100, 150, 140, 250};
  ped.box3d = Box3D{1.8, 0.6, 0.8, -8.0, 1.6, 20.0, -2.9};
  return {car, ped};
}

TEST(Flip, TwiceIsTheIdentityOnImageLabelsAndCamera) {
  cv::Mat image(20, 30, CV_8UC3);
  cv::randu(image, 0, 255);
  cv::Mat twice;
  cv::flip(image, twice, 1);
  cv::flip(twice, twice, 1);
  EXPECT_EQ(cv::norm(image, twice, cv::NORM_INF), 0);
  for (bool exact : {true, false}) {
    std::vector<KittiObject> objects = SomeObjects();
    FlipObjects(&objects, 1242, exact);
    EXPECT_NE(objects[0].box.x1, SomeObjects()[0].box.x1);
    FlipObjects(&objects, 1242, exact);
    for (size_t i = 0; i < objects.size(); ++i) {
      const KittiObject& a = objects[i];
      const KittiObject b = SomeObjects()[i];
      EXPECT_NEAR(a.box.x1, b.box.x1, 1e-9);
      EXPECT_NEAR(a.box.x2, b.box.x2, 1e-9);
      EXPECT_NEAR(a.box3d.x, b.box3d.x, 1e-12);
      EXPECT_NEAR(a.box3d.ry, b.box3d.ry, 1e-12);
      EXPECT_NEAR(a.alpha, b.alpha, 1e-12);
    }
  }
  const ProjectionMatrix p2 = KittiP2();
  EXPECT_LT((FlipCameraExact(FlipCameraExact(p2, 1242), 1242) - p2).cwiseAbs().maxCoeff(), 1e-9);
}

// Every corner of a flipped 3D box, projected with the flipped camera, lands on the mirror image
// of where the original corner projects in the original image.
TEST(Flip, FlippedLabelsReprojectOntoTheFlippedImage) {
  const int width = 1242, height = 375;
  const ProjectionMatrix p2 = KittiP2();
  for (bool exact : {true, false}) {
    SCOPED_TRACE(exact ? "exact" : "official");
    const ProjectionMatrix flipped_p2 = exact ? FlipCameraExact(p2, width) : FlipCameraOfficial(p2, width, height);
    std::vector<KittiObject> flipped = SomeObjects();
    FlipObjects(&flipped, width, exact);
    const double mirror = exact ? width - 1 : width;
    for (size_t i = 0; i < flipped.size(); ++i) {
      const auto corners = BoxCorners(SomeObjects()[i].box3d);
      const auto flipped_corners = BoxCorners(flipped[i].box3d);
      for (int c = 0; c < 8; ++c) {
        // The official camera ignores P2[2,3] (its projection divides by z), so compare it that way.
        const auto project = [&](const ProjectionMatrix& p, const Eigen::Vector3d& x) {
          const Eigen::Vector3d h = p * x.homogeneous();
          return Eigen::Vector2d(h(0) / x.z(), h(1) / x.z());
        };
        const Eigen::Vector2d original = exact ? *ProjectPoint(p2, corners.col(c)) : project(p2, corners.col(c));
        // A flipped box's corner order is mirrored too; find the matching corner.
        double best = 1e9;
        for (int k = 0; k < 8; ++k) {
          const Eigen::Vector2d f = exact ? *ProjectPoint(flipped_p2, flipped_corners.col(k))
                                          : project(flipped_p2, flipped_corners.col(k));
          best = std::min(best, (f - Eigen::Vector2d(mirror - original.x(), original.y())).norm());
        }
        EXPECT_LT(best, exact ? 1e-6 : 0.05) << "object " << i << " corner " << c;
      }
    }
  }
}

TEST(Augment, DrawsFollowTheirProbabilitiesAndBounds) {
  AugmentOptions o;
  o.flip = 0.5;
  o.crop = 1;
  o.mixup = 0;
  std::mt19937_64 rng(5);
  int flips = 0;
  for (int i = 0; i < 2000; ++i) {
    const AugmentDraw d = DrawAugmentation(o, rng);
    flips += d.flip;
    EXPECT_TRUE(d.crop);
    EXPECT_FALSE(d.mix);
    EXPECT_GE(d.crop_factor, 0.6);
    EXPECT_LE(d.crop_factor, 1.4);
    EXPECT_LE(std::abs(d.shift_x), 0.2);
    EXPECT_LE(std::abs(d.shift_y), 0.2);
  }
  EXPECT_NEAR(flips, 1000, 100);
  o.mixup = 1;
  o.beta_alpha = 0.4;
  const AugmentDraw d = DrawAugmentation(o, rng);
  EXPECT_TRUE(d.mix);
  EXPECT_GT(d.lambda, 0);
  EXPECT_LT(d.lambda, 1);
  o.flip_camera = "mirror";
  EXPECT_NE(o.Validate(), "");
}

TEST(Augment, BlendIsPilsTruncatedMix) {
  cv::Mat a(1, 2, CV_8UC3, cv::Scalar(10, 200, 255)), b(1, 2, CV_8UC3, cv::Scalar(21, 0, 0));
  const cv::Mat m = BlendLikePil(a, b, 0.5);
  EXPECT_EQ(m.at<cv::Vec3b>(0, 0), cv::Vec3b(15, 100, 127));  // 15.5 -> 15, 127.5 -> 127
}

// A small synthetic root with KITTI's four cameras; val frames are deleted after writing, so
// anything that reads one fails.
class MixupRoot : public ::testing::Test {
 protected:
  void SetUp() override {
    synth::SynthDatasetOptions o;
    o.num_frames = 24;
    o.seed = 3;
    o.num_threads = 2;
    synth::WriteSynthDataset(dir_.path(), o);
    root_ = std::make_unique<KittiRoot>(dir_.path());
    train_ = root_->ReadSplit("train");
    for (const std::string& id : root_->ReadSplit("val")) {
      for (const std::string& f : {root_->ImagePath(id), root_->LabelPath(id), root_->CalibPath(id)}) fs::remove(f);
    }
  }
  testing::ScratchDir dir_;
  std::unique_ptr<KittiRoot> root_;
  std::vector<std::string> train_;
};

TEST_F(MixupRoot, PartnersHaveIdenticalIntrinsicsAndComeFromTheSplit) {
  const SplitFrames frames(*root_, train_);
  const std::set<std::string> train(train_.begin(), train_.end());
  std::mt19937_64 rng(1);
  int found = 0;
  for (int round = 0; round < 5; ++round) {
    for (const std::string& id : train_) {
      const std::optional<std::string> partner = frames.FindPartner(id, rng);
      if (!partner) continue;
      ++found;
      EXPECT_TRUE(train.count(*partner)) << *partner;
      EXPECT_NE(*partner, id);
      const ProjectionMatrix a = ReadCalibrationFile(root_->CalibPath(id)).P2();
      const ProjectionMatrix b = ReadCalibrationFile(root_->CalibPath(*partner)).P2();
      EXPECT_EQ(static_cast<float>(a(0, 0)), static_cast<float>(b(0, 0)));
      EXPECT_EQ(static_cast<float>(a(0, 2)), static_cast<float>(b(0, 2)));
      EXPECT_EQ(static_cast<float>(a(1, 2)), static_cast<float>(b(1, 2)));
    }
  }
  EXPECT_GT(found, 20);
}

TEST_F(MixupRoot, MixedTargetsAreTheUnionOfBothFrames) {
  const SplitFrames frames(*root_, train_);
  std::mt19937_64 rng(2);
  FrameGeometry g;
  int checked = 0;
  for (const std::string& id : train_) {
    const std::optional<std::string> partner = frames.FindPartner(id, rng);
    if (!partner) continue;
    AugmentDraw draw;
    draw.mix = true;
    draw.partner = *partner;
    const TrainFrame mixed = LoadTrainFrame(*root_, id, g, draw);
    const TrainFrame alone = LoadTrainFrame(*root_, id, g);
    const TrainFrame other = LoadTrainFrame(*root_, *partner, g);
    if (alone.image_width != other.image_width) continue;
    EXPECT_EQ(mixed.targets.NumObjects(), alone.targets.NumObjects() + other.targets.NumObjects()) << id;
    for (size_t i = 0; i < mixed.targets.heatmap.size(); ++i) {
      ASSERT_EQ(mixed.targets.heatmap[i], std::max(alone.targets.heatmap[i], other.targets.heatmap[i])) << i;
    }
    // The partner's objects follow the frame's label lines.
    const int first = static_cast<int>(ReadLabelFile(root_->LabelPath(id)).size());
    for (int k = 0; k < 50 - first; ++k) {
      EXPECT_EQ(mixed.targets.mask_2d[first + k], other.targets.mask_2d[k]);
      if (other.targets.mask_2d[k]) EXPECT_EQ(mixed.targets.indices[first + k], other.targets.indices[k]);
    }
    if (++checked == 3) break;
  }
  EXPECT_EQ(checked, 3);
}

TEST_F(MixupRoot, FlipAndCropKeepTargetsInsideTheInput) {
  FrameGeometry g;
  AugmentDraw draw;
  draw.flip = true;
  draw.crop = true;
  draw.crop_factor = 0.7;
  draw.shift_x = 0.1;
  const TrainFrame plain = LoadTrainFrame(*root_, train_[0], g);
  const TrainFrame f = LoadTrainFrame(*root_, train_[0], g, draw);
  EXPECT_NEAR(f.coord_range[2] - f.coord_range[0], 0.7 * f.image_width, 1e-3);
  EXPECT_NEAR((f.coord_range[0] + f.coord_range[2]) / 2, f.image_width * 0.6, 1e-3);
  EXPECT_GT(f.targets.NumObjects(), 0);
  EXPECT_NE(f.p2(0, 2), plain.p2(0, 2));  // the flipped camera
  for (int k = 0; k < 50; ++k) {
    if (!f.targets.mask_2d[k]) continue;
    EXPECT_GE(f.targets.indices[k], 0);
    EXPECT_LT(f.targets.indices[k], 320 * 96);
  }
}

}  // namespace
}  // namespace monolss::nn
