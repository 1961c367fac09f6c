// Parity of the LibTorch network with the official implementation's tensors (the fixture's
// infer_000001.pt), from the fixture checkpoint.
#include <gtest/gtest.h>

#include "core/error.h"
#include "nn/monolss_net.h"
#include "nn/state_dict.h"
#include "nn/torch_tensors.h"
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
  const nn::DenseOutputs out = (*net_)->ForwardDense(Reference("input"));
  ExpectClose(out.backbone_level5, "backbone_level5");
  ExpectClose(out.feature, "neck_feature");
  ExpectClose(out.heatmap_logits, "heatmap_logits");
  ExpectClose(out.offset_2d, "offset_2d");
  ExpectClose(out.size_2d, "size_2d");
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
