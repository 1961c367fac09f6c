#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "monolss/core/eval/depth_error_model.h"
#include "monolss/core/detection.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/iou.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/synth/synth_dataset.h"
#include "monolss/core/synth/synth_predictions.h"
#include "monolss/core/synth/synth_render.h"
#include "monolss/core/synth/synth_scene.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

// The object of the scene that a label describes (same 3D box).
const synth::SynthObject* ObjectOf(const synth::SynthScene& scene, const KittiObject& label) {
  for (const synth::SynthObject& o : scene.objects) {
    if (o.box.x == label.box3d.x && o.box.z == label.box3d.z) return &o;
  }
  return nullptr;
}

// Independent silhouette masks: each object's hull rasterised alone on a canvas padded by
// `pad` pixels around the image.
cv::Mat HullMask(const synth::SynthObject& o, const ProjectionMatrix& P, int width, int height, int pad) {
  cv::Mat mask(height + 2 * pad, width + 2 * pad, CV_8U, cv::Scalar(0));
  std::vector<cv::Point> hull;
  for (const Eigen::Vector2d& p : synth::ProjectedHull(o.box, P)) {
    hull.emplace_back(cvRound(p.x()) + pad, cvRound(p.y()) + pad);
  }
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  return mask;
}

TEST(SynthScene, SameSeedSameSceneAndImage) {
  const synth::SynthScene a = synth::GenerateScene(11, 5), b = synth::GenerateScene(11, 5), c = synth::GenerateScene(12, 5);
  ASSERT_EQ(a.labels.size(), b.labels.size());
  for (size_t i = 0; i < a.labels.size(); ++i) {
    EXPECT_EQ(FormatLabelLine(a.labels[i], 6), FormatLabelLine(b.labels[i], 6));
  }
  EXPECT_EQ(cv::norm(synth::RenderScene(a), synth::RenderScene(b), cv::NORM_INF), 0);
  ASSERT_FALSE(a.labels.empty());
  ASSERT_FALSE(c.labels.empty());
  EXPECT_NE(FormatLabelLine(a.labels[0], 6), FormatLabelLine(c.labels[0], 6));  // another seed
}

TEST(SynthScene, ObjectsStandOnTheGroundApartInBirdsEyeViewAndInRange) {
  int objects = 0;
  std::set<std::string> types;
  for (int f = 0; f < 60; ++f) {
    const synth::SynthScene s = synth::GenerateScene(3, f);
    for (size_t i = 0; i < s.objects.size(); ++i) {
      const Box3D& b = s.objects[i].box;
      ++objects;
      types.insert(s.objects[i].type);
      EXPECT_NEAR(b.y, s.ground.YAt(b.x, b.z), 0.0051);  // quantised to 2 decimals
      EXPECT_GE(b.z, 4.0);
      EXPECT_LE(b.z, 70.0);
      EXPECT_NEAR(s.ground.height, 1.65, 0.2);
      for (size_t j = 0; j < i; ++j) EXPECT_EQ(IouBev(b, s.objects[j].box), 0.0);
    }
  }
  EXPECT_GT(objects, 300);
  EXPECT_EQ(types.size(), 5u);
}

TEST(SynthScene, TruncationAndOcclusionAgreeWithIndependentPixelMasks) {
  const int pad = 700;
  int checked_truncation = 0, checked_occlusion = 0, truncated = 0, occluded = 0;
  for (int f = 0; f < 30; ++f) {
    const synth::SynthScene s = synth::GenerateScene(21, f);
    const ProjectionMatrix& P = s.calib.P2();
    const cv::Rect image_rect(pad, pad, s.width, s.height);
    for (const KittiObject& label : s.labels) {
      if (label.type == "DontCare") continue;
      const synth::SynthObject* object = ObjectOf(s, label);
      ASSERT_NE(object, nullptr);
      bool fits = true;  // the canvas must hold the whole silhouette
      for (const Eigen::Vector2d& p : synth::ProjectedHull(object->box, P)) {
        fits = fits && p.x() > -pad && p.y() > -pad && p.x() < s.width + pad && p.y() < s.height + pad;
      }
      if (!fits) continue;
      const cv::Mat own = HullMask(*object, P, s.width, s.height, pad);
      const double total = cv::countNonZero(own);
      const double inside = cv::countNonZero(own(image_rect));
      if (total < 400) continue;  // too few pixels for a 1% comparison
      ++checked_truncation;
      const double truncation = 1 - inside / total;
      EXPECT_NEAR(label.truncated, truncation, 0.02) << "frame " << f;
      truncated += label.truncated > 0.05;
      // Occluders: the objects nearer to the camera.
      const double distance = std::hypot(object->box.x, object->box.z);
      cv::Mat covered(own.size(), CV_8U, cv::Scalar(0));
      for (const synth::SynthObject& other : s.objects) {
        if (std::hypot(other.box.x, other.box.z) < distance) {
          covered |= HullMask(other, P, s.width, s.height, pad);
        }
      }
      const cv::Mat own_in_image = own(image_rect);
      const double hidden = cv::countNonZero(own_in_image & covered(image_rect));
      const double fraction = hidden / std::max(1.0, inside);
      if (std::fabs(fraction - 0.15) < 0.02 || std::fabs(fraction - 0.5) < 0.02) continue;
      ++checked_occlusion;
      EXPECT_EQ(label.occluded, synth::OcclusionLevel(fraction)) << "frame " << f << " hidden " << fraction;
      occluded += label.occluded > 0;
    }
  }
  EXPECT_GT(checked_truncation, 100);
  EXPECT_GT(truncated, 10);  // the test covers truncated objects
  EXPECT_GT(occluded, 20);   // and occluded ones
  EXPECT_GT(checked_occlusion, 100);
}

class SynthDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    synth::SynthDatasetOptions options;
    options.num_frames = 80;
    options.seed = 5;
    options.num_threads = 2;
    options.preview_path = dir_->path() + "/preview.png";
    synth::WriteSynthDataset(dir_->path() + "/kitti", options);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Root() { return dir_->path() + "/kitti"; }
  static ScratchDir* dir_;
};
ScratchDir* SynthDataset::dir_ = nullptr;

TEST_F(SynthDataset, WritesAKittiRoot) {
  const KittiRoot root(Root());
  EXPECT_EQ(root.ReadSplit("trainval").size(), 80u);
  EXPECT_EQ(root.ReadSplit("val").size(), 20u);
  EXPECT_EQ(root.ReadSplit("train").size(), 60u);
  for (const std::string& id : root.ReadSplit("val")) {
    const cv::Mat image = cv::imread(root.ImagePath(id));
    ASSERT_FALSE(image.empty()) << id;
    EXPECT_NO_THROW(ReadCalibrationFile(root.CalibPath(id)));
  }
  EXPECT_GT(fs::file_size(dir_->path() + "/preview.png"), 10000u);
  EXPECT_TRUE(fs::exists(Root() + "/training/image_sizes.txt"));
}

TEST_F(SynthDataset, PngIsTheLosslessRendering) {
  const synth::SynthScene scene = synth::GenerateScene(5, 7);
  const cv::Mat image = cv::imread(KittiRoot(Root()).ImagePath("000007"));
  EXPECT_EQ(cv::norm(image, synth::RenderScene(scene), cv::NORM_INF), 0);
}

TEST_F(SynthDataset, UntruncatedUnoccludedBoxesAreTheProjectionOfTheirRounded3DBoxes) {
  const KittiRoot root(Root());
  int checked = 0;
  for (const std::string& id : root.ReadSplit("trainval")) {
    const Calibration calib = ReadCalibrationFile(root.CalibPath(id));
    const cv::Mat image = cv::imread(root.ImagePath(id));
    for (const KittiObject& l : ReadLabelFile(root.LabelPath(id))) {
      if (l.type == "DontCare" || l.truncated > 0 || l.occluded > 0) continue;
      const std::optional<Box2D> p = ProjectedImageBox(l.box3d, calib.P2(), image.cols, image.rows);
      ASSERT_TRUE(p.has_value());
      EXPECT_NEAR(p->x1, l.box.x1, 1.0);
      EXPECT_NEAR(p->y1, l.box.y1, 1.0);
      EXPECT_NEAR(p->x2, l.box.x2, 1.0);
      EXPECT_NEAR(p->y2, l.box.y2, 1.0);
      EXPECT_NEAR(l.alpha, AlphaFromRotationY(l.box3d.ry, l.box3d.x, l.box3d.z), 0.02);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST_F(SynthDataset, GroundTruthAgainstItselfIsOneHundred) {
  const KittiRoot root(Root());
  const auto frames = eval::LoadEvalFrames(root.LabelDir(), root.LabelDir(), root.ReadSplit("trainval"));
  eval::EvalOptions options;
  options.classes = {eval::MakeEvalClass("Car")};
  const eval::EvalResult r = eval::Evaluate(frames, options);
  ASSERT_GT(r.classes[0].num_gt[0], 45);
  for (eval::EvalCurve c : {eval::EvalCurve::kImage, eval::EvalCurve::kBev, eval::EvalCurve::k3D}) {
    for (int d = 0; d < eval::kNumDifficulties; ++d) {
      EXPECT_DOUBLE_EQ(r.classes[0].curves[static_cast<int>(c)].ap_r40[d], 100.0);
    }
  }
}

TEST_F(SynthDataset, SameSeedSameBytesWhateverTheThreadCount) {
  ScratchDir other;
  synth::SynthDatasetOptions options;
  options.num_frames = 12;
  options.seed = 5;
  options.num_threads = 1;
  synth::WriteSynthDataset(other.path(), options);
  for (const char* file : {"training/image_2/000003.png", "training/label_2/000011.txt",
                           "training/calib/000000.txt", "ImageSets/val.txt"}) {
    const std::string mine = testing::ReadFile(Root() + "/" + file);
    EXPECT_FALSE(mine.empty()) << file;
    if (std::string(file) == "ImageSets/val.txt") continue;  // 80 vs 12 frames
    EXPECT_EQ(mine, testing::ReadFile(other.path() + "/" + file)) << file;
  }
}

TEST_F(SynthDataset, PredictionsLookLikeAMonocularDetector) {
  ScratchDir out;
  synth::SynthPredictionOptions options;
  options.seed = 9;
  synth::WriteSynthPredictions(Root(), "trainval", out.path(), options);
  const KittiRoot root(Root());
  double sum_abs_err = 0, sum_sigma = 0, sum_cross = 0, sum_err2 = 0, sum_sigma2 = 0;
  int n = 0;
  for (const std::string& id : root.ReadSplit("trainval")) {
    const std::vector<Detection> dets = ReadDetections(out.path() + "/" + id + ".txt");
    const std::vector<KittiObject> gt = ReadLabelFile(root.LabelPath(id));
    for (const Detection& d : dets) {
      ASSERT_TRUE(d.samples.has_value());
      double total = 0;
      for (double p : d.samples->selection) total += p;
      EXPECT_NEAR(total, 1.0, 1e-9);
      const int best = static_cast<int>(
          std::max_element(d.samples->selection.begin(), d.samples->selection.end()) -
          d.samples->selection.begin());
      EXPECT_DOUBLE_EQ(d.samples->depth[best], d.depth);
      EXPECT_NEAR(d.object.box3d.z, d.depth, 0.006);  // the .txt has 2 decimals
      // The error of detections of a ground-truth object (same 2D box roughly).
      for (const KittiObject& g : gt) {
        if (g.type != d.object.type || Iou2D(g.box, d.object.box) < 0.7) continue;
        const double err = std::fabs(d.depth - g.box3d.z) + 1e-3;
        const double a = std::log(err), b = std::log(d.depth_sigma);
        sum_abs_err += a, sum_sigma += b, sum_cross += a * b, sum_err2 += a * a, sum_sigma2 += b * b;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 200);
  const double cov = sum_cross / n - sum_abs_err / n * sum_sigma / n;
  const double corr = cov / std::sqrt((sum_err2 / n - std::pow(sum_abs_err / n, 2)) *
                                      (sum_sigma2 / n - std::pow(sum_sigma / n, 2)));
  EXPECT_GT(corr, 0.3) << "predicted sigma must track the actual error";

  const auto frames = eval::LoadEvalFrames(root.LabelDir(), out.path(), root.ReadSplit("trainval"));
  eval::EvalOptions eval;
  eval.classes = {eval::MakeEvalClass("Car")};
  const eval::EvalResult r = eval::Evaluate(frames, eval);
  const double ap2d = r.classes[0].curves[0].ap_r40[1], ap3d = r.classes[0].curves[3].ap_r40[1];
  EXPECT_GT(ap2d, 60);
  EXPECT_LT(ap2d, 99);
  EXPECT_GT(ap3d, 3);
  EXPECT_LT(ap3d, 40);  // monocular 3D is much harder than 2D

  // Same seed, same bytes.
  ScratchDir again;
  synth::WriteSynthPredictions(Root(), "val", again.path(), options);
  EXPECT_EQ(testing::ReadFile(again.path() + "/000007.json"),
            testing::ReadFile(out.path() + "/000007.json"));
}

// Drives: the same objects (same type, size and paint) from frame to frame, moved along their
// headings at their speeds against the camera's own drive, standing on a ground plane that
// turns slowly; a camera of one's own.
TEST(SynthSequence, ObjectsMoveAlongTheirHeadingsOnTheGround) {
  synth::SynthSceneOptions options;
  options.camera = ParseIntrinsics("1000,1000,960,540");
  options.width = 1920;
  options.height = 1080;
  ASSERT_EQ(options.Validate(), "");
  const synth::SynthScene first = synth::GenerateSequenceFrame(9, 2, 0, options);
  const synth::SynthScene later = synth::GenerateSequenceFrame(9, 2, 5, options);
  EXPECT_EQ(first.camera_index, -1);
  EXPECT_EQ(first.calib.P2(), options.camera->P2());
  EXPECT_EQ(later.width, 1920);
  // Step 0 is the drive's scene itself.
  EXPECT_EQ(first.objects.size(), synth::GenerateScene(9, 2, options).objects.size());
  const double angle = std::acos(std::min(1.0, first.ground.normal.dot(later.ground.normal)));
  EXPECT_GT(angle, 0);
  EXPECT_LT(angle, 0.05);
  int matched = 0, moving = 0;
  for (const synth::SynthObject& o : later.objects) {
    EXPECT_NEAR(o.box.y, later.ground.YAt(o.box.x, o.box.z), 0.006);
    for (const synth::SynthObject& p : first.objects) {
      if (p.colour != o.colour || p.type != o.type || p.box.l != o.box.l) continue;
      ++matched;
      // 0.5 s: at most (14 m/s + 12 m/s) * 0.5 s apart, and the object's own motion is along its heading.
      const double dx = o.box.x - p.box.x, dz = o.box.z - p.box.z;
      EXPECT_LT(std::hypot(dx, dz), 13.1) << o.type;
      EXPECT_EQ(o.box.ry, p.box.ry);
      EXPECT_EQ(o.speed, p.speed);
      moving += o.speed > 0;
    }
  }
  EXPECT_GE(matched, static_cast<int>(later.objects.size()));
  EXPECT_GT(moving, 0);
  EXPECT_NE(first.labels.size(), 0u);
  // The camera's drive alone brings every standing object nearer.
  for (const synth::SynthObject& o : later.objects) {
    if (o.speed > 0) continue;
    for (const synth::SynthObject& p : first.objects) {
      if (p.colour == o.colour && p.type == o.type && p.box.l == o.box.l) {
        EXPECT_LT(o.box.z, p.box.z - 2.4);
      }
    }
  }
}

TEST(SynthSequence, DatasetKeepsWholeDrivesInVal) {
  testing::ScratchDir dir;
  synth::SynthDatasetOptions options;
  options.num_frames = 16;
  options.sequence_length = 4;
  options.scene.width = 400;
  options.scene.height = 160;
  synth::WriteSynthDataset(dir.path(), options);
  EXPECT_EQ(testing::ReadFile(dir.path() + "/ImageSets/val.txt"), "000012\n000013\n000014\n000015\n");
}

TEST(SynthOptions, AreValidated) {
  synth::SynthSceneOptions options;
  EXPECT_TRUE(options.Validate().empty());
  options.classes = {"Car", "Tram"};
  EXPECT_NE(options.Validate().find("Tram"), std::string::npos);
  options.classes = {"Car"};
  options.width = 10;
  options.height = 10;
  EXPECT_FALSE(options.Validate().empty());
  options.width = 640;
  options.height = 480;
  options.camera = ParseIntrinsics("500,500,320,240");
  EXPECT_EQ(options.Validate(), "");
  options.camera->distortion = {0.1, 0, 0, 0};
  EXPECT_NE(options.Validate().find("pinhole cameras only"), std::string::npos);
  options.camera = ParseIntrinsics("-500,500,320,240");
  EXPECT_NE(options.Validate().find("must be positive"), std::string::npos);
  options.width = options.height = 0;
  EXPECT_NE(options.Validate().find("needs the image size"), std::string::npos);
  synth::SynthDatasetOptions dataset;
  dataset.num_frames = 0;
  EXPECT_FALSE(dataset.Validate().empty());
  dataset.num_frames = 10;
  dataset.sequence_length = -1;
  EXPECT_NE(dataset.Validate().find("sequence length"), std::string::npos);
}

TEST(DepthErrorModel, DefaultsAreTheFitToTheRealMonodlePredictions) {
  MONOLSS_REQUIRE_SHARED();
  const std::string kitti = testing::SharedDir() + "/kitti";
  const KittiRoot root(kitti);
  const auto frames = eval::LoadEvalFrames(root.LabelDir(), kitti + "/predictions/monodle_val_dev/data",
                                     root.ReadSplit("val_dev"));
  const eval::DepthErrorFit fit = eval::FitDepthErrors(frames);
  const eval::DepthErrorModel defaults;
  EXPECT_NEAR(fit.model.sigma_linear, defaults.sigma_linear, 5e-7);
  EXPECT_NEAR(fit.model.sigma_quadratic, defaults.sigma_quadratic, 5e-8);
  EXPECT_NEAR(fit.model.bias_quadratic, defaults.bias_quadratic, 5e-8);
  EXPECT_EQ(fit.matched, 5281);
  EXPECT_GT(fit.bins.size(), 8u);
}

}  // namespace
}  // namespace monolss
