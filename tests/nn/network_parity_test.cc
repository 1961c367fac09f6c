// Parity of the LibTorch network with the official implementation's tensors (the fixture's
// infer_000001.pt), from the fixture checkpoint.
#include <map>

#include <gtest/gtest.h>

#include "core/error.h"
#include <opencv2/imgcodecs.hpp>

#include "core/calibration.h"
#include "core/kitti_label.h"
#include "nn/train/decode.h"
#include "nn/detect/detector.h"
#include "nn/train/monolss_net.h"
#include "nn/train/roi_align.h"
#include "nn/train/state_dict.h"
#include "nn/train/torch_tensors.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

std::string Fixture(const std::string& name) {
  return testing::SharedDir() + "/fixtures/monolss_reference/" + name;
}

class NetworkParity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::SharedDir().empty()) return;
    torch::set_num_threads(2);
    net_ = new nn::MonoLssNet();
    const TorchFile checkpoint = ReadTorchFile(Fixture("checkpoint_zip.pth"));
    nn::LoadStateDict(**net_, checkpoint, "checkpoint_zip.pth");
    (*net_)->eval();
    reference_ = new TorchFile(ReadTorchFile(Fixture("infer_000001.pt")));
    tensors_ = new TorchTensors(*reference_);
  }
  static void TearDownTestSuite() {
    delete net_;
    delete tensors_;
    delete reference_;
  }
  static torch::Tensor Reference(const std::string& key) {
    const pickle::ValuePtr v = reference_->root->Get(key);
    if (!v || v->kind != pickle::Value::Kind::kTensor) throw std::runtime_error("no tap " + key);
    return tensors_->Get(v->tensor);
  }
  static void ExpectClose(const torch::Tensor& got, const std::string& key, double rtol = 1e-4,
                          double atol = 1e-4) {
    const torch::Tensor want = Reference(key).to(torch::kFloat32);
    ASSERT_EQ(got.sizes(), want.sizes()) << key;
    const double max_diff = (got - want).abs().max().item<double>();
    EXPECT_TRUE(torch::allclose(got, want, rtol, atol)) << key << ": max abs diff " << max_diff;
  }
  // Every dense tap of ForwardDense (level 5 with its own absolute tolerance).
  static void ExpectDenseTapsClose(const nn::DenseOutputs& out, double level5_atol = 1e-4) {
    ExpectClose(out.backbone_level5, "backbone_level5", 1e-4, level5_atol);
    ExpectClose(out.feature, "neck_feature");
    ExpectClose(out.heatmap_logits, "heatmap_logits");
    ExpectClose(out.offset_2d, "offset_2d");
    ExpectClose(out.size_2d, "size_2d");
  }
  static nn::MonoLssNet* net_;
  static TorchFile* reference_;
  static TorchTensors* tensors_;
};
nn::MonoLssNet* NetworkParity::net_ = nullptr;
TorchFile* NetworkParity::reference_ = nullptr;
TorchTensors* NetworkParity::tensors_ = nullptr;

TEST_F(NetworkParity, DenseTapsMatchTheOfficialTensors) {
  MONOLSS_REQUIRE_SHARED();
  torch::NoGradGuard no_grad;
  ExpectDenseTapsClose((*net_)->ForwardDense(Reference("input")));
}

// The inference graph (BatchNorm folded into the convolutions, oneDNN primitives, with and
// without Winograd convolutions) against the same official taps. The unfused network above
// meets 1e-4 exactly; folding and another summation order leave 1.2e-4 on level 5 (values up
// to 6.3), Winograd no more than direct, so that one tap gets atol 2e-4. Everything after it,
// down to the detections (below), stays within the README's tolerances.
TEST_F(NetworkParity, InferenceGraphMatchesTheOfficialTensors) {
  MONOLSS_REQUIRE_SHARED();
  torch::NoGradGuard no_grad;
  for (const bool winograd : {true, false}) {
    SCOPED_TRACE(winograd ? "winograd" : "direct");
    nn::MonoLssNet net;
    nn::LoadStateDict(*net, ReadTorchFile(Fixture("checkpoint_zip.pth")), "checkpoint_zip.pth");
    net->FuseForInference(winograd);
    ExpectDenseTapsClose(net->ForwardDense(Reference("input")), 2e-4);
  }
}

// The optimised detection path skips the dense 2D-box maps and runs the two heads at the peaks:
// the same values, also at the map's corners and edges, where the 3x3 neighbourhood is padded.
TEST_F(NetworkParity, BoxHeadsAtPeaksEqualTheDenseMaps) {
  MONOLSS_REQUIRE_SHARED();
  torch::NoGradGuard no_grad;
  const nn::DenseOutputs dense = (*net_)->ForwardDense(Reference("input"));
  nn::DenseOutputs sparse = dense;
  sparse.offset_2d = sparse.size_2d = torch::Tensor();
  const int64_t h = dense.feature.size(2), w = dense.feature.size(3);
  const torch::Tensor inds = torch::cat(
      {Reference("topk_inds"), torch::tensor({{int64_t{0}, w - 1, (h - 1) * w, h * w - 1, 5 * w, 7 * w - 1, w / 2}})}, 1);
  const nn::BoxesAtPeaks want = nn::BoxHeadsAt(**net_, dense, inds);
  const nn::BoxesAtPeaks got = nn::BoxHeadsAt(**net_, sparse, inds);
  ASSERT_EQ(got.offset.sizes(), want.offset.sizes());
  EXPECT_TRUE(torch::allclose(got.offset, want.offset, 1e-5, 1e-5)) << (got.offset - want.offset).abs().max().item<double>();
  EXPECT_TRUE(torch::allclose(got.size, want.size, 1e-5, 1e-5)) << (got.size - want.size).abs().max().item<double>();
  EXPECT_FALSE((*net_)->ForwardDense(Reference("input"), /*box_maps=*/false).offset_2d.defined());
}

TEST_F(NetworkParity, RoiHeadsMatchOnTheOfficialRoiFeatures) {
  MONOLSS_REQUIRE_SHARED();
  torch::NoGradGuard no_grad;
  for (const std::string prefix : {"", "synth_"}) {
    const nn::RoiHeadOutputs out = (*net_)->ForwardRoiHeads(Reference(prefix + "roi_feature"));
    ExpectClose(out.offset_3d, prefix + "offset_3d");
    ExpectClose(out.size_3d, prefix + "size_3d");
    ExpectClose(out.heading, prefix + "heading");
    ExpectClose(out.vis_depth_raw, prefix + "vis_depth_raw");
    ExpectClose(out.vis_depth_uncer.squeeze(1), prefix + "vis_depth_uncer");
    ExpectClose(out.attention.squeeze(1), prefix + "attention_map");
  }
}

TEST_F(NetworkParity, PeaksMatchTheOfficialTopK) {
  MONOLSS_REQUIRE_SHARED();
  const nn::Peaks p = nn::TopKPeaks(Reference("heatmap_logits"), 50);
  EXPECT_TRUE(torch::equal(p.inds, Reference("topk_inds")));
  EXPECT_TRUE(torch::equal(p.cls_ids, Reference("topk_cls_ids")));
  EXPECT_TRUE(torch::equal(p.xs, Reference("topk_xs")));
  EXPECT_TRUE(torch::equal(p.ys, Reference("topk_ys")));
  ExpectClose(p.scores, "topk_scores", 1e-6, 1e-7);
}

// The RoI stage and decoding from the official dense outputs, for the real 2D maps and for the
// synthetic-RoI case (realistic box sizes: unclamped RoIs, boxes leaving the map, scale_depth
// 1.024, varying coordinate maps).
TEST_F(NetworkParity, RoiStageAndDecodingMatch) {
  MONOLSS_REQUIRE_SHARED();
  torch::NoGradGuard no_grad;
  const nn::Peaks peaks = nn::TopKPeaks(Reference("heatmap_logits"), 50);
  const torch::Tensor ratio = Reference("bbox_downsample_ratio");
  for (const std::string prefix : {"", "synth_"}) {
    SCOPED_TRACE(prefix.empty() ? "real" : "synthetic");
    const torch::Tensor offset = Reference(prefix.empty() ? "offset_2d" : "synth_offset_2d");
    const torch::Tensor size = Reference(prefix.empty() ? "size_2d" : "synth_size_2d");
    const torch::Tensor inds = Reference("topk_inds");
    const nn::BoxesAtPeaks at_peaks{nn::GatherAtCells(offset, inds), nn::GatherAtCells(size, inds)};
    const nn::RoiOutputs r = nn::RoiStage(**net_, Reference("neck_feature"), at_peaks, inds,
                                          Reference("topk_cls_ids"), Reference("calib_P2"),
                                          Reference("coord_range"));
    ExpectClose(r.boxes, prefix + "roi_boxes", 1e-6, 1e-6);
    ExpectClose(r.feature, prefix + "roi_feature");
    ExpectClose(r.scale_depth, prefix + "scale_depth_recomputed", 1e-6, 1e-6);
    ExpectClose(r.vis_depth, prefix + "vis_depth");
    ExpectClose(r.heads.vis_depth_raw, prefix + "vis_depth_raw");
    if (prefix.empty()) {
      EXPECT_TRUE(torch::equal(r.heads.attention.view({50, 49}).argmax(1), Reference("attention_argmax")));
    }
    const torch::Tensor dets = nn::ExtractDets(peaks, at_peaks, r, 50);
    ExpectClose(dets, prefix + "dets_raw");
    const std::vector<nn::DecodedBox> boxes = nn::DecodeDetections(
        dets[0], Reference("calib_P2")[0], ratio[0][0].item<double>(), ratio[0][1].item<double>(), 0.0,
        DetectorOptions().class_mean_sizes);
    const torch::Tensor want = Reference(prefix + "decoded_thr0");
    ASSERT_EQ(static_cast<int64_t>(boxes.size()), want.size(0));
    for (size_t i = 0; i < boxes.size(); ++i) {
      const nn::DecodedBox& b = boxes[i];
      const double got[14] = {double(b.cls), b.alpha, b.x1, b.y1, b.x2, b.y2, b.h, b.w, b.l,
                              b.x, b.y, b.z, b.ry, b.score};
      for (int c = 0; c < 14; ++c) {
        EXPECT_NEAR(got[c], want[i][c].item<double>(), 1e-4) << "row " << i << " column " << c;
      }
    }
  }
}

TEST(RoiAlign, MatchesTorchvisionLegacyOnEveryKindOfBox) {
  MONOLSS_REQUIRE_SHARED();
  const TorchFile file = ReadTorchFile(Fixture("roi_align_case.pt"));
  TorchTensors t(file);
  const auto get = [&](const char* key) { return t.Get(file.root->Get(key)->tensor); };
  const torch::Tensor out = nn::RoiAlign(get("feature"), get("boxes"), 7);
  const torch::Tensor want = get("output");
  const torch::Tensor kind = get("box_kind");
  for (int64_t i = 0; i < out.size(0); ++i) {
    EXPECT_TRUE(torch::allclose(out[i], want[i], 1e-5, 1e-6))
        << "box " << i << " kind " << kind[i].item<int64_t>() << " max diff "
        << (out[i] - want[i]).abs().max().item<double>();
  }
}

TEST(RoiAlign, BackwardMatchesFiniteDifferences) {
  torch::manual_seed(3);
  const torch::Tensor feature = torch::randn({2, 3, 9, 11}, torch::kFloat64).requires_grad_(true);
  const torch::Tensor boxes = torch::tensor({{0.0, 1.2, 0.7, 8.9, 6.1},    // inside
                                             {1.0, -2.0, -1.5, 4.0, 3.0},  // partly outside
                                             {1.0, 3.3, 2.2, 3.5, 2.4},    // tiny
                                             {0.0, 6.0, 5.0, 2.0, 1.0},    // inverted
                                             {0.0, 0.5, 0.5, 10.8, 8.9}},  // overlapping the first
                                            torch::kFloat64);
  const torch::Tensor weights = torch::randn({5, 3, 7, 7}, torch::kFloat64);
  (nn::RoiAlign(feature, boxes, 7) * weights).sum().backward();
  const torch::Tensor grad = feature.grad();
  torch::NoGradGuard no_grad;
  // RoIAlign is linear in the feature: central differences are exact up to rounding.
  for (int k = 0; k < 60; ++k) {
    const int64_t b = k % 2, c = k % 3, y = (k * 7) % 9, x = (k * 5) % 11;
    torch::Tensor plus = feature.detach().clone(), minus = feature.detach().clone();
    plus[b][c][y][x] += 1e-3;
    minus[b][c][y][x] -= 1e-3;
    const double numeric = ((nn::RoiAlign(plus, boxes, 7) * weights).sum() -
                            (nn::RoiAlign(minus, boxes, 7) * weights).sum()).item<double>() / 2e-3;
    EXPECT_NEAR(grad[b][c][y][x].item<double>(), numeric, 1e-8) << b << c << y << x;
  }
  EXPECT_GT(grad.abs().sum().item<double>(), 1.0);
}

// From the PNG and calib files to detections: our preprocessing, network and decoding give the
// official detection files (the %.6f ones) and the official threshold counts.
TEST(Detector, ReproducesTheOfficialDetectionsFromThePng) {
  MONOLSS_REQUIRE_SHARED();
  DetectorOptions options;
  options.weights_path = Fixture("checkpoint_zip.pth");
  options.num_threads = 2;
  options.score_threshold = 0;
  const Detector detector(options);
  const std::string kitti = testing::SharedDir() + "/kitti/training/";
  const std::map<std::string, size_t> counts_at_0065 = {{"000001", 6}, {"000002", 9}, {"000004", 18}};
  for (const auto& [id, count_0065] : counts_at_0065) {
    const cv::Mat image = cv::imread(kitti + "image_2/" + id + ".png");
    const Calibration calib = ReadCalibrationFile(kitti + "calib/" + id + ".txt");
    const std::vector<Detection> dets = detector.Detect(image, calib);
    const std::vector<KittiObject> want =
        ReadLabelFile(Fixture("dets_" + id + "_thr0.txt"), {LabelFormat::kResult, false});
    ASSERT_EQ(dets.size(), want.size()) << id;
    for (size_t i = 0; i < want.size(); ++i) {
      const KittiObject& g = dets[i].object;
      const KittiObject& w = want[i];
      EXPECT_EQ(g.type, w.type) << id << " " << i;
      const double got[14] = {g.alpha, g.box.x1, g.box.y1, g.box.x2, g.box.y2, g.box3d.h, g.box3d.w,
                              g.box3d.l, g.box3d.x, g.box3d.y, g.box3d.z, g.box3d.ry, *g.score, 0};
      const double exp[14] = {w.alpha, w.box.x1, w.box.y1, w.box.x2, w.box.y2, w.box3d.h, w.box3d.w,
                              w.box3d.l, w.box3d.x, w.box3d.y, w.box3d.z, w.box3d.ry, *w.score, 0};
      for (int c = 0; c < 13; ++c) EXPECT_NEAR(got[c], exp[c], 2e-4) << id << " row " << i << " col " << c;
      ASSERT_TRUE(dets[i].samples.has_value());
      EXPECT_NEAR(dets[i].depth, g.box3d.z, 1e-9);
      EXPECT_GT(dets[i].depth_sigma, 0);
    }
    const std::vector<KittiObject> at_0065 =
        ReadLabelFile(Fixture("dets_" + id + "_thr0.065.txt"), {LabelFormat::kResult, false});
    EXPECT_EQ(at_0065.size(), count_0065);
    // Above a threshold the RoI stage runs on the passing peaks only: the same detections, with
    // the same per-sample extras, as the rows of the unthresholded run that pass it.
    DetectorOptions strict = options;
    strict.score_threshold = 0.065;
    const std::vector<Detection> passing = Detector(strict).Detect(image, calib);
    ASSERT_EQ(passing.size(), count_0065) << id;
    size_t i = 0;  // the passing detections come in the order of the full run's rows
    for (const Detection& p : passing) {
      while (i < dets.size() && std::abs(*dets[i].object.score - *p.object.score) > 1e-6) ++i;
      ASSERT_LT(i, dets.size()) << id << ": a detection above the threshold that the full run lacks";
      const Detection& d = dets[i++];
      EXPECT_NEAR(p.object.box3d.z, d.object.box3d.z, 1e-5) << id;
      EXPECT_NEAR(p.object.box.x1, d.object.box.x1, 1e-4) << id;
      EXPECT_NEAR(p.object.box3d.ry, d.object.box3d.ry, 1e-5) << id;
      for (int s = 0; s < 49; ++s) {
        EXPECT_NEAR(p.samples->depth[s], d.samples->depth[s], 1e-4) << id << " sample " << s;
        EXPECT_NEAR(p.samples->sigma[s], d.samples->sigma[s], 1e-5) << id << " sample " << s;
        EXPECT_NEAR(p.samples->selection[s], d.samples->selection[s], 1e-6) << id << " sample " << s;
      }
    }
  }
  // Batched: each image's passing peaks sit at other slots of the (2*50) rows.
  DetectorOptions strict = options;
  strict.score_threshold = 0.065;
  const Detector batched(strict);
  std::vector<cv::Mat> images;
  std::vector<Calibration> calibs;
  for (const std::string id : {"000004", "000001"}) {
    images.push_back(cv::imread(kitti + "image_2/" + id + ".png"));
    calibs.push_back(ReadCalibrationFile(kitti + "calib/" + id + ".txt"));
  }
  const std::vector<std::vector<Detection>> together = batched.DetectBatch(images, calibs);
  ASSERT_EQ(together.size(), 2u);
  for (size_t b = 0; b < 2; ++b) {
    const std::vector<Detection> alone = batched.Detect(images[b], calibs[b]);
    ASSERT_EQ(together[b].size(), alone.size()) << b;
    for (size_t i = 0; i < alone.size(); ++i) {
      EXPECT_NEAR(together[b][i].object.box3d.z, alone[i].object.box3d.z, 1e-5) << b << " " << i;
      EXPECT_NEAR(*together[b][i].object.score, *alone[i].object.score, 1e-6) << b << " " << i;
      EXPECT_NEAR(together[b][i].samples->depth[24], alone[i].samples->depth[24], 1e-4) << b << " " << i;
    }
  }
  DetectorOptions none = options;
  none.score_threshold = 1.0;  // no peak reaches it: the RoI stage keeps one slot, decodes none
  const std::string id = "000001";
  EXPECT_TRUE(Detector(none).Detect(cv::imread(kitti + "image_2/" + id + ".png"),
                                    ReadCalibrationFile(kitti + "calib/" + id + ".txt")).empty());
}

TEST(Detector, RejectsBadOptionsAndWeights) {
  MONOLSS_REQUIRE_SHARED();
  DetectorOptions options;
  EXPECT_THROW(Detector{options}, Error);  // no weights
  options.weights_path = Fixture("pickle_features_zip.pth");
  EXPECT_THROW(Detector{options}, Error);  // not MonoLSS weights
  options.weights_path = Fixture("README.md");
  EXPECT_THROW(Detector{options}, Error);  // not a checkpoint
  options.weights_path = Fixture("checkpoint_zip.pth");
  options.input_width = 640;  // a model trained at another size
  EXPECT_EQ(options.Validate(), "");
  options.input_width = 650;
  EXPECT_NE(options.Validate().find("multiples of 32"), std::string::npos);
  options.input_width = 1280;
  options.roi_size = 5;
  EXPECT_NE(options.Validate().find("7x7"), std::string::npos);
  options.roi_size = 7;
  options.class_mean_sizes[1][2] = -3.9;
  EXPECT_NE(options.Validate().find("mean sizes"), std::string::npos);
}

TEST_F(NetworkParity, SavedCheckpointsLoadBackIdentically) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const std::string path = dir.path() + "/checkpoint_epoch_3.pth";
  nn::SaveCheckpoint(**net_, 3, path);
  const TorchFile saved = ReadTorchFile(path);
  EXPECT_EQ(saved.root->Get("epoch")->i, 3);
  const pickle::ValuePtr state = saved.root->Get("model_state");
  EXPECT_EQ(state->dict.size(), 374u);  // the official entry count, in the official order
  const TorchFile official = ReadTorchFile(Fixture("checkpoint_zip.pth"));
  const pickle::ValuePtr official_state = official.root->Get("model_state");
  ASSERT_EQ(official_state->dict.size(), state->dict.size());
  for (size_t i = 0; i < state->dict.size(); ++i) {
    EXPECT_EQ(state->dict[i].first->s, official_state->dict[i].first->s) << i;
  }
  EXPECT_EQ(state->attributes.at("_metadata")->Get("backbone.base_layer.1")->Get("version")->i, 2);
  nn::MonoLssNet fresh;
  nn::LoadStateDict(*fresh, saved, path);
  const auto a = (*net_)->named_parameters(), b = fresh->named_parameters();
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();
  for (const auto& buf : (*net_)->named_buffers()) {
    EXPECT_TRUE(torch::equal(buf.value(), fresh->named_buffers()[buf.key()])) << buf.key();
  }
}

TEST(StateDict, MismatchedCheckpointsAreReportedByName) {
  MONOLSS_REQUIRE_SHARED();
  nn::MonoLssNet net;
  const TorchFile wrong = ReadTorchFile(Fixture("pickle_features_zip.pth"));
  try {
    nn::LoadStateDict(*net, wrong, "pickle_features_zip.pth");
    FAIL() << "loaded a foreign checkpoint";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("missing (374)"), std::string::npos) << what;
    EXPECT_NE(what.find("unexpected"), std::string::npos) << what;
    EXPECT_NE(what.find("conv.weight"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace monolss
