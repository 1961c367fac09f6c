// Parity of the LibTorch network (training's, eager) with the official implementation's tensors
// (the fixture's infer_000001.pt), from the fixture checkpoint: the second reference beside the
// torch-free engine (tests/nn/detect_parity_test.cc), and the network that training runs.
#include <ATen/Version.h>
#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgcodecs.hpp>

#include "monolss/core/calibration.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_label.h"
#include "monolss/nn/detect/detector.h"
#include "monolss/nn/train/internal/decode.h"
#include "monolss/nn/train/internal/detect_net.h"
#include "monolss/nn/train/internal/monolss_net.h"
#include "monolss/nn/train/internal/roi_align.h"
#include "monolss/nn/train/internal/state_dict.h"
#include "monolss/nn/train/internal/torch_tensors.h"
#include "tests/core/test_support.h"
#include "tests/nn/isa.h"
#include "tests/nn/near_ties.h"

namespace monolss {
namespace {

// ATen's kernel level, from its build summary ("CPU capability usage: AVX2").
std::string AtenCapability() {
  const std::string config = at::show_config(), key = "CPU capability usage: ";
  const size_t at = config.find(key);
  const char* env = std::getenv("ATEN_CPU_CAPABILITY");
  const std::string level =
      at == std::string::npos
          ? "unknown"
          : config.substr(at + key.size(), config.find('\n', at) - at - key.size());
  return "ATen " + level + " (ATEN_CPU_CAPABILITY" +
         (env ? std::string("=") + env : std::string(" unset")) + ")";
}
const ::testing::Environment* const kIsa =
    ::testing::AddGlobalTestEnvironment(new testing::IsaEnvironment(AtenCapability));

using testing::kAttentionTol;
using testing::kMaxNearTieFraction;

std::vector<float> Floats(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

std::string Fixture(const std::string& name) {
  return testing::SharedDir() + "/fixtures/monolss_reference/" + name;
}

class NetworkParity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::SharedDir().empty()) return;
    torch::set_num_threads(2);
    net_ = new train::MonoLssNet();
    const torchio::TorchFile checkpoint = torchio::ReadTorchFile(Fixture("checkpoint_zip.pth"));
    train::LoadStateDict(**net_, checkpoint, "checkpoint_zip.pth");
    (*net_)->eval();
    reference_ = new torchio::TorchFile(torchio::ReadTorchFile(Fixture("infer_000001.pt")));
    tensors_ = new train::TorchTensors(*reference_);
  }
  static void TearDownTestSuite() {
    delete net_;
    delete tensors_;
    delete reference_;
  }
  static torch::Tensor Reference(const std::string& key) {
    const torchio::pickle::ValuePtr v = reference_->root->Get(key);
    if (!v || v->kind != torchio::pickle::Value::Kind::kTensor) throw std::runtime_error("no tap " + key);
    return tensors_->Get(v->tensor);
  }
  static void ExpectClose(const torch::Tensor& got, const std::string& key, double rtol = 1e-4,
                          double atol = 1e-4) {
    const torch::Tensor want = Reference(key).to(torch::kFloat32);
    ASSERT_EQ(got.sizes(), want.sizes()) << key;
    const double max_diff = (got - want).abs().max().item<double>();
    testing::PrintParity(key, max_diff, want.abs().max().item<double>(), atol, rtol);
    EXPECT_TRUE(torch::allclose(got, want, rtol, atol)) << key << ": max abs diff " << max_diff;
  }
  // Every dense tap of ForwardDense (level 5 with its own absolute tolerance).
  static void ExpectDenseTapsClose(const train::DenseOutputs& out, double level5_atol = 1e-4) {
    ExpectClose(out.backbone_level5, "backbone_level5", 1e-4, level5_atol);
    ExpectClose(out.feature, "neck_feature");
    ExpectClose(out.heatmap_logits, "heatmap_logits");
    ExpectClose(out.offset_2d, "offset_2d");
    ExpectClose(out.size_2d, "size_2d");
  }
  static train::MonoLssNet* net_;
  static torchio::TorchFile* reference_;
  static train::TorchTensors* tensors_;
};
train::MonoLssNet* NetworkParity::net_ = nullptr;
torchio::TorchFile* NetworkParity::reference_ = nullptr;
train::TorchTensors* NetworkParity::tensors_ = nullptr;

TEST_F(NetworkParity, DenseTapsMatchTheOfficialTensors) {
  MONOLSS_REQUIRE_SHARED();
  torch::NoGradGuard no_grad;
  ExpectDenseTapsClose((*net_)->ForwardDense(Reference("input")));
}

TEST_F(NetworkParity, RoiHeadsMatchOnTheOfficialRoiFeatures) {
  MONOLSS_REQUIRE_SHARED();
  torch::NoGradGuard no_grad;
  for (const std::string prefix : {"", "synth_"}) {
    const train::RoiHeadOutputs out = (*net_)->ForwardRoiHeads(Reference(prefix + "roi_feature"));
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
  const train::Peaks p = train::TopKPeaks(Reference("heatmap_logits"), 50);
  const auto ranked = [](const torch::Tensor& inds, const torch::Tensor& cls,
                         const torch::Tensor& scores) {
    std::vector<testing::RankedPeak> out;
    for (int64_t i = 0; i < inds.numel(); ++i) {
      out.push_back({inds.view(-1)[i].item<int64_t>(),
                     static_cast<int>(cls.view(-1)[i].item<int64_t>()),
                     scores.view(-1)[i].item<float>()});
    }
    return out;
  };
  // The same logits on both sides: only the sigmoid's vectorised rounding may differ, by an ulp
  // or two of scores below 0.1.
  const double score_tol = 2e-7;
  const torch::Tensor scores = torch::sigmoid(Reference("heatmap_logits")).clamp(1e-4, 1 - 1e-4);
  EXPECT_TRUE(testing::ComparePeaks("top-50 peaks", ranked(p.inds, p.cls_ids, p.scores),
                                    ranked(Reference("topk_inds"), Reference("topk_cls_ids"),
                                           Reference("topk_scores")),
                                    Floats(scores), 96, 320, score_tol)
                  .Check(kMaxNearTieFraction));
  EXPECT_TRUE(torch::equal(p.xs, (p.inds % 320).to(p.xs.dtype())));
  EXPECT_TRUE(torch::equal(p.ys, p.inds.div(320, "floor").to(p.ys.dtype())));
}

// The RoI stage and decoding from the official dense outputs, for the real 2D maps and for the
// synthetic-RoI case (realistic box sizes: unclamped RoIs, boxes leaving the map, scale_depth
// 1.024, varying coordinate maps).
TEST_F(NetworkParity, RoiStageAndDecodingMatch) {
  MONOLSS_REQUIRE_SHARED();
  torch::NoGradGuard no_grad;
  const train::Peaks peaks = train::TopKPeaks(Reference("heatmap_logits"), 50);
  const torch::Tensor ratio = Reference("bbox_downsample_ratio");
  for (const std::string prefix : {"", "synth_"}) {
    SCOPED_TRACE(prefix.empty() ? "real" : "synthetic");
    const torch::Tensor offset = Reference(prefix.empty() ? "offset_2d" : "synth_offset_2d");
    const torch::Tensor size = Reference(prefix.empty() ? "size_2d" : "synth_size_2d");
    const torch::Tensor inds = Reference("topk_inds");
    const train::BoxesAtPeaks at_peaks{train::GatherAtCells(offset, inds), train::GatherAtCells(size, inds)};
    const train::RoiOutputs r = train::RoiStage(**net_, Reference("neck_feature"), at_peaks, inds,
                                          Reference("topk_cls_ids"), Reference("calib_P2"),
                                          Reference("coord_range"));
    ExpectClose(r.boxes, prefix + "roi_boxes", 1e-6, 1e-6);
    ExpectClose(r.feature, prefix + "roi_feature");
    ExpectClose(r.scale_depth, prefix + "scale_depth_recomputed", 1e-6, 1e-6);
    ExpectClose(r.vis_depth, prefix + "vis_depth");
    ExpectClose(r.heads.vis_depth_raw, prefix + "vis_depth_raw");
    // The LSS cell whose depth decoding takes: where the official logits are a near-tie, float
    // rounding may choose another cell, and that row's depth-dependent columns are not compared.
    const torch::Tensor official_attention = Reference(prefix + "attention_map").view({50, 49});
    ExpectClose(r.heads.attention.view({50, 7, 7}), prefix + "attention_map", 0, kAttentionTol);
    const torch::Tensor argmax = r.heads.attention.view({50, 49}).argmax(1);
    if (prefix.empty()) {
      EXPECT_TRUE(torch::equal(official_attention.argmax(1), Reference("attention_argmax")));
    }
    std::vector<bool> near_tie;
    const torch::Tensor argmax_cpu = argmax.contiguous();
    EXPECT_TRUE(testing::CompareArgmax(prefix + "attention argmax",
                                       std::vector<int64_t>(argmax_cpu.data_ptr<int64_t>(),
                                                            argmax_cpu.data_ptr<int64_t>() + 50),
                                       Floats(official_attention), 49, kAttentionTol, &near_tie)
                    .Check(kMaxNearTieFraction));
    const torch::Tensor chose_other =
        argmax != official_attention.argmax(1);  // only near-ties, checked above
    const torch::Tensor dets = train::ExtractDets(peaks, at_peaks, r, 50);
    torch::Tensor got_dets = dets.clone(), want_dets = Reference(prefix + "dets_raw").clone();
    for (int64_t i = 0; i < 50; ++i) {
      if (chose_other[i].item<bool>()) got_dets[0][i][35] = want_dets[0][i][35] = 0;  // the depth
    }
    const double max_diff = (got_dets - want_dets).abs().max().item<double>();
    testing::PrintParity(prefix + "dets_raw", max_diff, want_dets.abs().max().item<double>(), 1e-4,
                         1e-4);
    EXPECT_TRUE(torch::allclose(got_dets, want_dets, 1e-4, 1e-4))
        << prefix << "dets_raw: max abs diff " << max_diff;
    const auto boxes = train::DecodeDetections(
        dets[0], Reference("calib_P2")[0], ratio[0][0].item<double>(), ratio[0][1].item<double>(), 0.0,
        detect::DetectorOptions().class_mean_sizes);
    const torch::Tensor want = Reference(prefix + "decoded_thr0");
    ASSERT_EQ(static_cast<int64_t>(boxes.size()), want.size(0));
    for (size_t i = 0; i < boxes.size(); ++i) {
      const detect::DecodedBox& b = boxes[i].second;
      const double got[14] = {double(b.cls), b.alpha, b.x1, b.y1, b.x2, b.y2, b.h, b.w, b.l,
                              b.x, b.y, b.z, b.ry, b.score};
      for (int c = 0; c < 14; ++c) {
        const bool depth_dependent = c >= 9 && c <= 12;  // x, y, z, ry
        if (depth_dependent && chose_other[static_cast<int64_t>(i)].item<bool>()) continue;
        EXPECT_NEAR(got[c], want[i][c].item<double>(), 1e-4) << "row " << i << " column " << c;
      }
    }
  }
}

TEST(RoiAlign, MatchesTorchvisionLegacyOnEveryKindOfBox) {
  MONOLSS_REQUIRE_SHARED();
  const torchio::TorchFile file = torchio::ReadTorchFile(Fixture("roi_align_case.pt"));
  train::TorchTensors t(file);
  const auto get = [&](const char* key) { return t.Get(file.root->Get(key)->tensor); };
  const torch::Tensor out = train::RoiAlign(get("feature"), get("boxes"), 7);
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
  (train::RoiAlign(feature, boxes, 7) * weights).sum().backward();
  const torch::Tensor grad = feature.grad();
  torch::NoGradGuard no_grad;
  // RoIAlign is linear in the feature: central differences are exact up to rounding.
  for (int k = 0; k < 60; ++k) {
    const int64_t b = k % 2, c = k % 3, y = (k * 7) % 9, x = (k * 5) % 11;
    torch::Tensor plus = feature.detach().clone(), minus = feature.detach().clone();
    plus[b][c][y][x] += 1e-3;
    minus[b][c][y][x] -= 1e-3;
    const double numeric = ((train::RoiAlign(plus, boxes, 7) * weights).sum() -
                            (train::RoiAlign(minus, boxes, 7) * weights).sum()).item<double>() / 2e-3;
    EXPECT_NEAR(grad[b][c][y][x].item<double>(), numeric, 1e-8) << b << c << y << x;
  }
  EXPECT_GT(grad.abs().sum().item<double>(), 1.0);
}

// Training's eager detection path (its in-process evaluation) gives the official detections too.
TEST_F(NetworkParity, EagerDetectionReproducesTheOfficialDetections) {
  MONOLSS_REQUIRE_SHARED();
  detect::DetectorOptions options;
  options.score_threshold = 0;
  const std::string kitti = testing::SharedDir() + "/kitti/training/";
  const cv::Mat image = cv::imread(kitti + "image_2/000001.png");
  const Calibration calib = ReadCalibrationFile(kitti + "calib/000001.txt");
  const std::vector<Detection> dets = train::DetectWithNetwork(**net_, options, {image}, {calib})[0];
  const std::vector<KittiObject> want = ReadLabelFile(Fixture("dets_000001_thr0.txt"), {LabelFormat::kResult, false});
  ASSERT_EQ(dets.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(dets[i].object.box3d.z, want[i].box3d.z, 2e-4) << i;
    EXPECT_NEAR(dets[i].object.box.x1, want[i].box.x1, 2e-4) << i;
    EXPECT_NEAR(*dets[i].object.score, *want[i].score, 2e-4) << i;
  }
}

TEST_F(NetworkParity, SavedCheckpointsLoadBackIdentically) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const std::string path = dir.path() + "/checkpoint_epoch_3.pth";
  train::SaveCheckpoint(**net_, 3, path);
  const torchio::TorchFile saved = torchio::ReadTorchFile(path);
  EXPECT_EQ(saved.root->Get("epoch")->i, 3);
  const torchio::pickle::ValuePtr state = saved.root->Get("model_state");
  EXPECT_EQ(state->dict.size(), 374u);  // the official entry count, in the official order
  const torchio::TorchFile official = torchio::ReadTorchFile(Fixture("checkpoint_zip.pth"));
  const torchio::pickle::ValuePtr official_state = official.root->Get("model_state");
  ASSERT_EQ(official_state->dict.size(), state->dict.size());
  for (size_t i = 0; i < state->dict.size(); ++i) {
    EXPECT_EQ(state->dict[i].first->s, official_state->dict[i].first->s) << i;
  }
  EXPECT_EQ(state->attributes.at("_metadata")->Get("backbone.base_layer.1")->Get("version")->i, 2);
  train::MonoLssNet fresh;
  train::LoadStateDict(*fresh, saved, path);
  const auto a = (*net_)->named_parameters(), b = fresh->named_parameters();
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();
  for (const auto& buf : (*net_)->named_buffers()) {
    EXPECT_TRUE(torch::equal(buf.value(), fresh->named_buffers()[buf.key()])) << buf.key();
  }
}

TEST(StateDict, MismatchedCheckpointsAreReportedByName) {
  MONOLSS_REQUIRE_SHARED();
  train::MonoLssNet net;
  const torchio::TorchFile wrong = torchio::ReadTorchFile(Fixture("pickle_features_zip.pth"));
  try {
    train::LoadStateDict(*net, wrong, "pickle_features_zip.pth");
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
