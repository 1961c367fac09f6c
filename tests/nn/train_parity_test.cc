// Parity of the training path with the official implementation (the fixture's train_batch.pt
// and lss_unit_case.pt): targets built from the real frames 000000 and 000003, train-mode
// outputs, every loss term with LSS off and on, the LSS mask and the gradients.
#include <gtest/gtest.h>

#include <cmath>

#include "monolss/core/kitti_root.h"
#include "monolss/nn/train/internal/losses.h"
#include "monolss/nn/train/internal/lss.h"
#include "monolss/nn/train/internal/state_dict.h"
#include "monolss/nn/train/internal/torch_tensors.h"
#include "monolss/nn/train/internal/train_batch.h"
#include "tests/core/test_support.h"
#include "tests/nn/near_ties.h"

namespace monolss {
namespace {

std::string Fixture(const std::string& name) {
  return testing::SharedDir() + "/fixtures/monolss_reference/" + name;
}

class Reference {
 public:
  explicit Reference(const std::string& name) : file_(torchio::ReadTorchFile(Fixture(name))), tensors_(file_) {}
  torch::Tensor operator()(const std::string& key) {
    const torchio::pickle::ValuePtr v = file_.root->Get(key);
    if (!v || v->kind != torchio::pickle::Value::Kind::kTensor) throw std::runtime_error("no tap " + key);
    return tensors_.Get(v->tensor);
  }

 private:
  torchio::TorchFile file_;
  train::TorchTensors tensors_;
};

void ExpectClose(const torch::Tensor& got, const torch::Tensor& want_any, const std::string& what,
                 double rtol, double atol) {
  const torch::Tensor want = want_any.to(torch::kFloat32);
  ASSERT_EQ(got.sizes(), want.sizes()) << what;
  const double max_diff = (got.to(torch::kFloat32) - want).abs().max().item<double>();
  testing::PrintParity(what, max_diff, want.abs().max().item<double>(), atol, rtol);
  EXPECT_TRUE(torch::allclose(got.to(torch::kFloat32), want, rtol, atol))
      << what << ": max abs diff " << max_diff << " (max |want| " << want.abs().max().item<double>() << ")";
}

class TrainParity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::SharedDir().empty()) return;
    torch::set_num_threads(2);
    ref_ = new Reference("train_batch.pt");
    const KittiRoot root(testing::SharedDir() + "/kitti");
    train::FrameGeometry geometry;
    frames_ = new std::vector<train::TrainFrame>{train::LoadTrainFrame(root, "000000", geometry),
                                              train::LoadTrainFrame(root, "000003", geometry)};
    batch_ = new train::TrainBatch(train::Collate(*frames_));
  }
  static void TearDownTestSuite() {
    delete ref_;
    delete frames_;
    delete batch_;
  }
  static Reference* ref_;
  static std::vector<train::TrainFrame>* frames_;
  static train::TrainBatch* batch_;
};
Reference* TrainParity::ref_ = nullptr;
std::vector<train::TrainFrame>* TrainParity::frames_ = nullptr;
train::TrainBatch* TrainParity::batch_ = nullptr;

TEST_F(TrainParity, InputsAndTargetsEqualTheOfficialDataset) {
  MONOLSS_REQUIRE_SHARED();
  Reference& ref = *ref_;
  const torch::Tensor u8 = ref("input_uint8_nhwc");
  for (int b = 0; b < 2; ++b) {
    const cv::Mat& ours = (*frames_)[b].rgb_u8;
    ASSERT_EQ(ours.rows * ours.cols * 3, u8[b].numel());
    EXPECT_EQ(0, std::memcmp(ours.data, u8[b].contiguous().data_ptr<uint8_t>(), u8[b].numel()))
        << "frame " << b << ": the resampled input differs";
  }
  EXPECT_TRUE(torch::equal(batch_->calibs, ref("calibs")));
  EXPECT_TRUE(torch::equal(batch_->coord_ranges, ref("coord_ranges")));
  for (const char* key : {"indices", "heading_bin", "cls_ids", "mask_2d"}) {
    const torch::Tensor ours = std::string(key) == "indices"       ? batch_->indices
                               : std::string(key) == "heading_bin" ? batch_->heading_bin
                               : std::string(key) == "cls_ids"     ? batch_->cls_ids
                                                                   : batch_->mask_2d;
    EXPECT_TRUE(torch::equal(ours, ref(std::string("target_") + key))) << key;
  }
  const std::pair<const char*, const torch::Tensor*> floats[] = {
      {"heatmap", &batch_->heatmap},     {"size_2d", &batch_->size_2d},
      {"offset_2d", &batch_->offset_2d}, {"offset_3d", &batch_->offset_3d},
      {"size_3d", &batch_->size_3d},     {"depth", &batch_->depth},
      {"heading_res", &batch_->heading_res}, {"vis_depth", &batch_->vis_depth}};
  for (const auto& [key, ours] : floats) ExpectClose(*ours, ref(std::string("target_") + key), key, 0, 1e-6);
  EXPECT_EQ(batch_->NumObjects(), 2);
}

// Both cases from one forward pass: LSS off (epoch 0) and LSS on with the stored Gumbel draw.
TEST_F(TrainParity, OutputsLossesAndGradientsEqualTheOfficialOnes) {
  MONOLSS_REQUIRE_SHARED();
  Reference& ref = *ref_;
  train::MonoLssNet net;
  train::LoadStateDict(*net, torchio::ReadTorchFile(Fixture("checkpoint_zip.pth")), "checkpoint_zip.pth");
  net->train();
  const train::TrainOutputs out = train::ForwardTrain(*net, *batch_);
  ASSERT_TRUE(out.has_rois);
  // Outputs and losses: the fixture README's tolerances. The largest measured on AVX2 and below
  // (see the gradients): 3.7e-5 on vis_depth (of 10.6), 1.5e-4 on the depth loss (of 88.3).
  ExpectClose(out.dense.heatmap_logits, ref("out_heatmap_logits"), "heatmap", 1e-4, 1e-4);
  ExpectClose(out.dense.offset_2d, ref("out_offset_2d"), "offset_2d", 1e-4, 1e-4);
  ExpectClose(out.dense.size_2d, ref("out_size_2d"), "size_2d", 1e-4, 1e-4);
  ExpectClose(out.rois.boxes, ref("roi_boxes"), "roi_boxes", 1e-4, 1e-4);
  ExpectClose(out.rois.feature, ref("roi_feature"), "roi_feature", 1e-4, 1e-4);
  ExpectClose(out.rois.heads.offset_3d, ref("out_offset_3d"), "offset_3d", 0, 1e-4);
  ExpectClose(out.rois.heads.size_3d, ref("out_size_3d"), "size_3d", 0, 1e-4);
  ExpectClose(out.rois.heads.heading, ref("out_heading"), "heading", 0, 1e-4);
  ExpectClose(out.rois.vis_depth, ref("out_vis_depth"), "vis_depth", 1e-4, 1e-4);
  ExpectClose(out.rois.heads.vis_depth_uncer.squeeze(1), ref("out_vis_depth_uncer"), "uncer", 0, 1e-4);
  ExpectClose(out.rois.heads.attention.squeeze(1), ref("out_attention_map"), "attention", 0, 1e-4);
  out.rois.heads.attention.retain_grad();

  train::LossOptions lss_on;
  lss_on.lss = true;
  const train::LossTerms e0 = train::ComputeLosses(out, *batch_, train::LossOptions{});
  const train::LossTerms e120 = train::ComputeLosses(out, *batch_, lss_on, ref("gumbel_exponential_sample"));
  for (int k = 0; k < train::kNumLossTerms; ++k) {
    const std::string name = train::LossTermName(static_cast<train::LossTerm>(k));
    ExpectClose(e0.terms[k], ref("e0_loss_" + name + "_loss"), "e0 " + name, 1e-5, 1e-6);
    ExpectClose(e120.terms[k], ref("e120_loss_" + name + "_loss"), "e120 " + name, 1e-5, 1e-6);
  }
  const std::array<double, train::kNumLossTerms> ones = {1, 1, 1, 1, 1, 1, 1};
  ExpectClose(e0.Weighted(ones), ref("e0_loss_total_sum_tensor").squeeze(), "e0 total", 1e-5, 1e-6);

  // Parameter gradients, each relative to its own scale (a gradient is a sum over the batch's
  // cells, RoIs and samples, so its rounding follows the size of the summed terms, not of each
  // element): every |got - want| <= rel * max|want|, and ||got - want|| <= rel * ||want||.
  // The fixture was recorded with AVX-512; measured against it on an AVX2-only CPU with oneDNN
  // forced to AVX2, AVX and SSE4.1 and ATen to avx2 and default (5 combinations):
  // - the heads' gradients differ by at most 3.7e-6 of their scale (vis_depth.2.weight): rel 5e-5;
  // - the attention head's weight by 9e-6: rel 1e-4;
  // - the first layer's (backbone.base_layer.0.weight: 2 x 384 x 1280 pixels, back through the
  //   whole network with train-mode BatchNorm) by 1.2e-3 to 2.1e-3 of its scale (relative L2
  //   1.9e-3 to 2.7e-3); the fixture's own 1- against 2-thread spread is 4.4e-4: rel 1e-2.
  // A wrong loss term or LSS mask moves these by far more (and the loss terms above already fail).
  const auto expect_gradient = [&](const torch::Tensor& got, const torch::Tensor& want,
                                   const std::string& what, double rel) {
    const double scale = want.abs().max().item<double>();
    ExpectClose(got, want, what, 0, rel * scale);
    const double rel_l2 = ((got - want).norm() / want.norm()).item<double>();
    EXPECT_LE(rel_l2, rel) << what << ": relative L2 difference";
  };
  const auto params = net->named_parameters();
  const char* grads[] = {"backbone.base_layer.0.weight", "heatmap.2.weight", "heatmap.2.bias",
                         "offset_2d.2.bias", "size_2d.2.bias", "offset_3d.4.bias", "size_3d.4.bias",
                         "heading.4.bias", "vis_depth.2.weight", "vis_depth.2.bias",
                         "vis_depth_uncer.2.bias"};
  for (const std::string& c : {std::string("e0"), std::string("e120")}) {
    SCOPED_TRACE(c);
    net->zero_grad();
    (c == "e0" ? e0 : e120).Weighted(ones).backward({}, /*retain_graph=*/c == "e0");
    for (const char* name : grads) {
      const bool deep = std::string(name).rfind("backbone", 0) == 0;
      expect_gradient(params[name].grad(), ref(c + "_grad_" + name), c + " grad " + name,
                      deep ? 1e-2 : 5e-5);
    }
    if (c == "e120") {
      // The attention logits' gradient (through the LSS softmax: y_i (u_i - sum_j y_j u_j), a
      // difference of terms of the row's scale): relative to its scale; measured <= 1.0e-5.
      const torch::Tensor g = out.rois.heads.attention.grad().squeeze(1);
      const torch::Tensor want_g = ref("e120_grad_attention_map");
      ExpectClose(g, want_g, "grad attention map", 0, 1e-4 * want_g.abs().max().item<double>());
      expect_gradient(params["attention.2.weight"].grad(), ref("e120_grad_attention.2.weight"),
                      "attention.2.weight", 1e-4);
      // The bias's gradient is the sum of the 98 attention-logit gradients, which cancel exactly
      // (softmax rows): its true value is 0 and both sides are rounding. Its difference is bounded
      // by the differences of the summed terms plus the rounding of two 98-term float sums.
      const double eps32 = std::ldexp(1.0, -24), n = static_cast<double>(want_g.numel());
      const double bound = (g - want_g).abs().sum().item<double>() +
                           2 * n * eps32 * want_g.abs().sum().item<double>();
      ExpectClose(params["attention.2.bias"].grad(), ref("e120_grad_attention.2.bias"),
                  "attention.2.bias", 0, bound);
    }
  }
}

TEST_F(TrainParity, LssMaskEqualsTheOfficialOnTheStoredDraw) {
  MONOLSS_REQUIRE_SHARED();
  Reference& ref = *ref_;
  const torch::Tensor mask = train::LssMask(ref("e120_lss_logits"), {}, ref("gumbel_exponential_sample"));
  ExpectClose(mask, ref("e120_lss_mask"), "mask", 1e-5, 1e-7);
}

TEST(LssUnitCase, ThresholdingBranchAndGradientMatch) {
  MONOLSS_REQUIRE_SHARED();
  Reference ref("lss_unit_case.pt");
  const torch::Tensor logits = ref("logits").clone().requires_grad_(true);
  const torch::Tensor mask = train::LssMask(logits, {}, ref("exponential_sample"));
  ExpectClose(mask, ref("mask"), "mask", 1e-5, 1e-7);
  const torch::Tensor selected = (mask > 0).sum(1);
  EXPECT_TRUE(torch::equal(selected, ref("n_selected").to(torch::kLong))) << selected;
  (mask * ref("upstream_weight")).sum().backward();
  ExpectClose(logits.grad(), ref("grad_logits"), "grad logits", 1e-4, 1e-6);
}

TEST(LssUnitCase, PaperVariantKeepsExactlyTheCellsAboveTheGapWithWeightOne) {
  MONOLSS_REQUIRE_SHARED();
  Reference ref("lss_unit_case.pt");
  train::LssOptions paper;
  paper.variant = train::LssVariant::kPaper;
  const torch::Tensor mask = train::LssMask(ref("logits"), paper, ref("exponential_sample"));
  const torch::Tensor n = (mask > 0).sum(1);
  // The official code keeps one extra cell under the gap (2 and 4 for 1 and 3 dominant cells).
  EXPECT_EQ(n[1].item<int64_t>(), 1);
  EXPECT_EQ(n[2].item<int64_t>(), 3);
  EXPECT_EQ(n[0].item<int64_t>(), 49);  // no gap above the threshold: all cells
  EXPECT_TRUE(torch::all((mask == 0) | (mask == 1)).item<bool>());
}

}  // namespace
}  // namespace monolss
