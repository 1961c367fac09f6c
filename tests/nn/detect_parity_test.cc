// Parity of the torch-free inference engine (nn/detect) with the official implementation's
// tensors (the fixture's infer_000001.pt and roi_align_case.pt), stage by stage, from the
// fixture checkpoint. Tolerances: the fixture README's (float32 maps rtol/atol 1e-4, 3D heads
// and decoding atol 1e-4, integer taps exact).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "monolss/core/error.h"
#include "monolss/nn/detect/decode.h"
#include "monolss/nn/detect/detector.h"
#include "monolss/nn/detect/internal/network.h"
#include "monolss/nn/detect/internal/peaks.h"
#include "monolss/nn/detect/internal/roi_stage.h"
#include "monolss/nn/detect/internal/winograd.h"
#include "monolss/nn/detect/preprocess.h"
#include "monolss/nn/detect/roi_align.h"
#include "monolss/nn/torchio/torch_file.h"
#include "tests/core/test_support.h"
#include "tests/nn/fixture_tensors.h"
#include "tests/nn/isa.h"
#include "tests/nn/near_ties.h"

namespace monolss::detect {
namespace {

using testing::AllClose;
using testing::CompareArgmax;
using testing::ComparePeaks;
using testing::FixtureFile;
using testing::FixturePath;
using testing::FixtureTensor;
using testing::kAttentionTol;
using testing::kMaxNearTieFraction;

constexpr int64_t kH = 96, kW = 320;

// The absolute tolerance of the heatmap logits (the whole dense graph; values up to 5.6).
// Measured against the AVX-512 fixture on an AVX2-only CPU with oneDNN at AVX2, AVX and SSE4.1:
// at most 2.05e-5, a 5x margin. A peak may differ only where the reference is within twice the
// scores' share of it of a tie (the attention's tolerance: tests/nn/near_ties.h).
constexpr double kHeatmapTol = 1e-4;

const ::testing::Environment* const kIsa =
    ::testing::AddGlobalTestEnvironment(new testing::IsaEnvironment());

// The scores the official path ranks: sigmoid, clamped to [1e-4, 1 - 1e-4].
std::vector<float> ScoreMaps(const std::vector<float>& logits) {
  std::vector<float> scores(logits.size());
  for (size_t i = 0; i < logits.size(); ++i) {
    scores[i] = std::min(std::max(1.f / (1.f + std::exp(-logits[i])), 1e-4f), 1.f - 1e-4f);
  }
  return scores;
}

std::vector<testing::RankedPeak> Ranked(const std::vector<Peak>& peaks) {
  std::vector<testing::RankedPeak> ranked;
  for (const Peak& p : peaks) ranked.push_back({p.cell, p.cls, p.score});
  return ranked;
}

class EngineParity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::SharedDir().empty()) return;
    checkpoint_ = new torchio::TorchFile(torchio::ReadTorchFile(FixturePath("checkpoint_zip.pth")));
    network_ = new Network(*checkpoint_, "checkpoint_zip.pth", 384, 1280, {ConvolutionAlgorithm::kOwnWinograd});
    reference_ = new FixtureFile("infer_000001.pt");
  }
  static void TearDownTestSuite() {
    delete network_;
    delete checkpoint_;
    delete reference_;
  }
  static FixtureTensor Ref(const std::string& key) { return reference_->Get(key); }
  static std::vector<float> Values(const std::string& key) { return Ref(key).values; }
  static std::vector<Peak> OfficialPeaks() {
    const auto inds = Values("topk_inds"), cls = Values("topk_cls_ids"), scores = Values("topk_scores");
    std::vector<Peak> peaks(50);
    for (int i = 0; i < 50; ++i) {
      peaks[i].cell = static_cast<int64_t>(inds[i]);
      peaks[i].cls = static_cast<int>(cls[i]);
      peaks[i].score = scores[i];
      peaks[i].x = static_cast<float>(peaks[i].cell % kW);
      peaks[i].y = static_cast<float>(peaks[i].cell / kW);
    }
    return peaks;
  }

  static torchio::TorchFile* checkpoint_;
  static Network* network_;
  static FixtureFile* reference_;
};
torchio::TorchFile* EngineParity::checkpoint_ = nullptr;
Network* EngineParity::network_ = nullptr;
FixtureFile* EngineParity::reference_ = nullptr;

// Every fixed way this CPU can run the stride-1 3x3 convolutions: oneDNN's direct ones, the
// engine's Winograd on its widest path (and on AVX2 where that is AVX-512), oneDNN's Winograd
// where the CPU has one.
std::vector<std::pair<std::string, GraphOptions>> AlgorithmsOfThisCpu() {
  std::vector<std::pair<std::string, GraphOptions>> all = {
      {"direct", {ConvolutionAlgorithm::kDirect}},
      {"own winograd, widest path", {ConvolutionAlgorithm::kOwnWinograd}}};
  if (CpuRuns(VectorIsa::kAvx512)) {
    all.push_back({"own winograd avx2", {ConvolutionAlgorithm::kOwnWinograd, VectorIsa::kAvx2}});
    all.push_back({"onednn winograd", {ConvolutionAlgorithm::kOnednnWinograd}});
  }
  return all;
}

// The dense graph (BatchNorm folded; oneDNN and the engine's Winograd) against the official
// taps. Folding and another summation order leave 1.2e-4 on level 5 (values up to 6.3) with
// AVX-512 and at most 1.3e-4 with AVX2, AVX and SSE4.1, so that tap gets atol 2e-4 beside rtol
// 1e-4; the neck feature (measured <= 8.7e-5 of 7.5) rtol and atol 1e-4.
TEST_F(EngineParity, DenseTapsMatchTheOfficialTensors) {
  MONOLSS_REQUIRE_SHARED();
  const std::vector<float> input = Values("input");
  for (const auto& [name, options] : AlgorithmsOfThisCpu()) {
    SCOPED_TRACE(name);
    std::printf("[ ALGORITHM] %s\n", name.c_str());
    Network net(*checkpoint_, "checkpoint_zip.pth", 384, 1280, options);
    const DenseMaps maps = net.Dense(input.data());
    EXPECT_EQ(maps.height, kH);
    EXPECT_EQ(maps.width, kW);
    EXPECT_TRUE(AllClose("backbone_level5", maps.level5, Values("backbone_level5"), 1e-4, 2e-4));
    EXPECT_TRUE(AllClose("neck_feature", maps.feature, Values("neck_feature"), 1e-4, 1e-4));
    EXPECT_TRUE(AllClose("heatmap_logits", maps.heatmap, Values("heatmap_logits"), 0, kHeatmapTol));
  }
}

// Each layer's algorithm timed at load: the choice varies from run to run (a mix of direct and
// Winograd layers), so only the end of the chain is compared, the heatmap logits, with the
// tolerance of the fixed algorithms (measured: <= 2.3e-5 of 1e-4). The mix's level 5 and neck
// taps stay within ~1.4e-4, as the engine's Winograd alone does, but their combined tolerance
// was derived for fixed algorithms only.
TEST_F(EngineParity, LayersTimedAtLoadGiveTheOfficialHeatmap) {
  MONOLSS_REQUIRE_SHARED();
  const std::vector<float> input = Values("input");
  Network net(*checkpoint_, "checkpoint_zip.pth", 384, 1280, {ConvolutionAlgorithm::kFastest});
  EXPECT_TRUE(AllClose("heatmap_logits", net.Dense(input.data()).heatmap, Values("heatmap_logits"), 0, kHeatmapTol));
}

// Frames 000002 and 000004 (the fixture keeps their PIL-resampled input and heatmap only): the
// engine's heatmap from that input, and its peaks, against the official ones.
TEST_F(EngineParity, OtherFramesHeatmapsMatchFromTheirInputs) {
  MONOLSS_REQUIRE_SHARED();
  for (const std::string id : {"000002", "000004"}) {
    SCOPED_TRACE(id);
    const FixtureFile frame("infer_" + id + ".pt");
    const FixtureTensor u8 = frame.Get("input_uint8_hwc");
    cv::Mat rgb(static_cast<int>(u8.sizes[0]), static_cast<int>(u8.sizes[1]), CV_8UC3);
    for (size_t i = 0; i < u8.values.size(); ++i) rgb.data[i] = static_cast<uchar>(u8.values[i]);
    const std::vector<float> input = NormaliseImageNet(rgb);
    const DenseMaps maps = network_->Dense(input.data());
    const std::vector<float> want = frame.Get("heatmap_logits").values;
    EXPECT_TRUE(AllClose(id + " heatmap_logits", maps.heatmap, want, 0, kHeatmapTol));
    const std::vector<Peak> got = TopKPeaks(maps.heatmap.data(), 3, kH, kW, 50);
    const std::vector<Peak> official = TopKPeaks(want.data(), 3, kH, kW, 50);
    // sigmoid' <= 1/4: a score moves by at most a quarter of its logit's tolerance.
    const double score_tol = 0.25 * kHeatmapTol;
    EXPECT_TRUE(ComparePeaks(id + " top-50 peaks", Ranked(got), Ranked(official), ScoreMaps(want),
                             kH, kW, score_tol)
                    .Check(kMaxNearTieFraction));
  }
}

TEST_F(EngineParity, PeaksMatchTheOfficialTopK) {
  MONOLSS_REQUIRE_SHARED();
  const std::vector<float> logits = Values("heatmap_logits");
  const std::vector<Peak> got = TopKPeaks(logits.data(), 3, kH, kW, 50);
  const std::vector<Peak> want = OfficialPeaks();
  ASSERT_EQ(got.size(), 50u);
  // From the same logits: only the sigmoid differs (glibc's expf against ATen's vectorised one),
  // by an ulp or two of scores below 0.1.
  const double score_tol = 2e-7;
  EXPECT_TRUE(
      ComparePeaks("top-50 peaks", Ranked(got), Ranked(want), ScoreMaps(logits), kH, kW, score_tol)
          .Check(kMaxNearTieFraction));
  // Each peak's x and y are its cell's.
  for (const Peak& p : got) {
    EXPECT_EQ(p.x, p.cell % kW);
    EXPECT_EQ(p.y, p.cell / kW);
  }
}

// Equal scores come in a deterministic order: by score, then class-major, then cell.
TEST(Peaks, TiesAreOrderedByClassThenCell) {
  std::vector<float> logits(2 * 3 * 3, -20.f);  // two classes on a 3x3 map: all clamp to 1e-4
  logits[4] = 3.f;      // class 0, the centre: a peak that suppresses all its neighbours (to 0)
  logits[9 + 8] = 3.f;  // class 1, a corner: suppresses 4, 5, 7; cells 0-3 and 6 stay at 1e-4
  const std::vector<Peak> peaks = TopKPeaks(logits.data(), 2, 3, 3, 8);
  const std::vector<std::pair<int, int64_t>> want = {{0, 4}, {1, 8}, {1, 0}, {1, 1}, {1, 2}, {1, 3}, {1, 6}, {0, 0}};
  ASSERT_EQ(peaks.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(peaks[i].cls, want[i].first) << i;
    EXPECT_EQ(peaks[i].cell, want[i].second) << i;
  }
  EXPECT_FLOAT_EQ(peaks[2].score, 1e-4f);
  EXPECT_EQ(peaks[7].score, 0.f);
  EXPECT_EQ(peaks[1].x, 2.f);
  EXPECT_EQ(peaks[1].y, 2.f);
}

// The peak search against the plain one it replaced (every cell's 3x3 maximum, every cell
// ranked): the same peaks in the same order, on random heatmaps full of ties (logits on a
// coarse grid, many clamped to 1e-4 or 1 - 1e-4), for maps of one cell to the network's and k
// below and above the number of local maxima.
std::vector<Peak> PlainTopKPeaks(const std::vector<float>& logits, int classes, int64_t height, int64_t width, int k) {
  const int64_t plane = height * width;
  std::vector<Peak> candidates;
  for (int c = 0; c < classes; ++c) {
    std::vector<float> heat(plane), kept(plane);
    for (int64_t i = 0; i < plane; ++i) {
      const float s = 1.f / (1.f + std::exp(-logits[c * plane + i]));
      heat[i] = std::min(std::max(s, 1e-4f), 1.f - 1e-4f);
    }
    for (int64_t y = 0; y < height; ++y) {
      for (int64_t x = 0; x < width; ++x) {
        float best = heat[y * width + x];
        for (int64_t yy = std::max<int64_t>(y - 1, 0); yy <= std::min(y + 1, height - 1); ++yy) {
          for (int64_t xx = std::max<int64_t>(x - 1, 0); xx <= std::min(x + 1, width - 1); ++xx) {
            best = std::max(best, heat[yy * width + xx]);
          }
        }
        kept[y * width + x] = best == heat[y * width + x] ? best : 0.f;
      }
    }
    std::vector<int64_t> order(plane);
    for (int64_t i = 0; i < plane; ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](int64_t a, int64_t b) { return kept[a] > kept[b] || (kept[a] == kept[b] && a < b); });
    for (int64_t j = 0; j < std::min<int64_t>(k, plane); ++j) {
      Peak p;
      p.score = kept[order[j]], p.cell = order[j], p.cls = c;
      candidates.push_back(p);
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Peak& a, const Peak& b) { return a.score > b.score; });
  candidates.resize(std::min<size_t>(k, candidates.size()));
  return candidates;
}

TEST(Peaks, TheSameAsRankingEveryCell) {
  std::mt19937 rng(3);
  struct Map {
    int64_t height, width;
  };
  int compared = 0;
  for (const Map m : {Map{1, 1}, Map{1, 7}, Map{3, 3}, Map{5, 4}, Map{96, 320}}) {
    for (const int k : {1, 8, 50, 400}) {
      for (const float step : {0.5f, 4.f}) {  // logits on a grid of `step`, up to +-12 (many clamp)
        std::uniform_int_distribution<int> level(-static_cast<int>(12 / step), static_cast<int>(12 / step));
        std::vector<float> logits(3 * m.height * m.width);
        for (float& v : logits) v = level(rng) * step;
        const std::vector<Peak> got = TopKPeaks(logits.data(), 3, m.height, m.width, k);
        const std::vector<Peak> want = PlainTopKPeaks(logits, 3, m.height, m.width, k);
        ASSERT_EQ(got.size(), want.size()) << m.height << " x " << m.width << ", k " << k;
        for (size_t i = 0; i < want.size(); ++i) {
          ASSERT_TRUE(got[i].score == want[i].score && got[i].cell == want[i].cell && got[i].cls == want[i].cls)
              << m.height << " x " << m.width << ", k " << k << ", step " << step << ", peak " << i;
          EXPECT_EQ(got[i].x, got[i].cell % m.width);
          EXPECT_EQ(got[i].y, got[i].cell / m.width);
        }
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 40);
}

// The 2D-box heads at the peaks give the official dense maps' values there, also at the map's
// corners and edges, where the 3x3 neighbourhood is zero-padded.
TEST_F(EngineParity, BoxHeadsAtPeaksEqualTheOfficialDenseMaps) {
  MONOLSS_REQUIRE_SHARED();
  std::vector<int64_t> cells;
  for (const Peak& p : OfficialPeaks()) cells.push_back(p.cell);
  for (int64_t c : {int64_t{0}, kW - 1, (kH - 1) * kW, kH * kW - 1, 5 * kW, 7 * kW - 1, kW / 2}) cells.push_back(c);
  const std::vector<float> feature = Values("neck_feature");
  const std::vector<BoxAtPeak> got = network_->box_heads().At(feature.data(), kH, kW, cells);
  const std::vector<float> offset = Values("offset_2d"), size = Values("size_2d");
  std::vector<float> got_v, want_v;
  for (size_t i = 0; i < cells.size(); ++i) {
    for (int c = 0; c < 2; ++c) {
      got_v.push_back(got[i].offset[c]);
      want_v.push_back(offset[c * kH * kW + cells[i]]);
      got_v.push_back(got[i].size[c]);
      want_v.push_back(size[c * kH * kW + cells[i]]);
    }
  }
  EXPECT_TRUE(AllClose("2D heads at the peaks", got_v, want_v, 1e-4, 1e-5));
}

// On every path of this CPU: oneDNN's sgemm over im2col columns (direct, oneDNN's Winograd), the
// engine's Winograd on each of its paths.
TEST_F(EngineParity, RoiHeadsMatchOnTheOfficialRoiFeatures) {
  MONOLSS_REQUIRE_SHARED();
  for (const auto& [name, options] : AlgorithmsOfThisCpu()) {
    SCOPED_TRACE(name);
    std::printf("[ ALGORITHM] %s\n", name.c_str());
    const Network net(*checkpoint_, "checkpoint_zip.pth", 384, 1280, options);
    for (const std::string prefix : {"", "synth_"}) {
      SCOPED_TRACE(prefix.empty() ? "real" : "synthetic");
      const std::vector<float> rois = Values(prefix + "roi_feature");
      const std::vector<RoiHeadOutputs> out = net.roi_heads().Run(rois.data(), 50);
      std::vector<float> offset, size, heading, raw, uncer, attention;
      for (const RoiHeadOutputs& o : out) {
        offset.insert(offset.end(), o.offset_3d.begin(), o.offset_3d.end());
        size.insert(size.end(), o.size_3d.begin(), o.size_3d.end());
        heading.insert(heading.end(), o.heading.begin(), o.heading.end());
        raw.insert(raw.end(), o.vis_depth_raw.begin(), o.vis_depth_raw.end());
        uncer.insert(uncer.end(), o.vis_depth_uncer.begin(), o.vis_depth_uncer.end());
        attention.insert(attention.end(), o.attention.begin(), o.attention.end());
      }
      EXPECT_TRUE(AllClose(prefix + "offset_3d", offset, Values(prefix + "offset_3d"), 1e-4, 1e-4));
      EXPECT_TRUE(AllClose(prefix + "size_3d", size, Values(prefix + "size_3d"), 1e-4, 1e-4));
      EXPECT_TRUE(AllClose(prefix + "heading", heading, Values(prefix + "heading"), 1e-4, 1e-4));
      EXPECT_TRUE(
          AllClose(prefix + "vis_depth_raw", raw, Values(prefix + "vis_depth_raw"), 1e-4, 1e-4));
      EXPECT_TRUE(AllClose(prefix + "vis_depth_uncer", uncer, Values(prefix + "vis_depth_uncer"),
                           1e-4, 1e-4));
      EXPECT_TRUE(AllClose(prefix + "attention_map", attention, Values(prefix + "attention_map"),
                           1e-4, 1e-4));
    }
  }
}

// The heads keep their scratch between calls: a call with fewer RoIs after one with more gives
// the same outputs for its RoIs (nothing of the earlier call is left in the columns or the
// hidden values; an accumulating product fails here).
TEST_F(EngineParity, RoiHeadsAfterALargerCall) {
  MONOLSS_REQUIRE_SHARED();
  const std::vector<float> rois = Values("roi_feature");
  const Network direct(*checkpoint_, "checkpoint_zip.pth", 384, 1280, {ConvolutionAlgorithm::kDirect});
  // The engine's Winograd, then the sgemm.
  for (const Network* net : std::vector<const Network*>{network_, &direct}) {
    const std::vector<RoiHeadOutputs> all = net->roi_heads().Run(rois.data(), 50);
    constexpr int64_t kFirst = 43, kCount = 7;
    const std::vector<RoiHeadOutputs> some =
        net->roi_heads().Run(rois.data() + kFirst * kRoiChannels * kRoiCells, kCount);
    ASSERT_EQ(static_cast<int64_t>(some.size()), kCount);
    for (int64_t i = 0; i < kCount; ++i) {
      const RoiHeadOutputs &a = all[kFirst + i], &b = some[i];
      for (int k = 0; k < 24; ++k) EXPECT_NEAR(a.heading[k], b.heading[k], 1e-5) << i;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.size_3d[k], b.size_3d[k], 1e-5) << i;
      for (int cell = 0; cell < kRoiCells; ++cell) {
        EXPECT_NEAR(a.vis_depth_raw[cell], b.vis_depth_raw[cell], 1e-5) << i;
        EXPECT_NEAR(a.attention[cell], b.attention[cell], 1e-5) << i;
      }
    }
    EXPECT_TRUE(net->roi_heads().Run(rois.data(), 0).empty());
  }
}

// The RoI stage and decoding from the official dense outputs, for the real 2D maps and for the
// synthetic-RoI case (realistic box sizes: unclamped RoIs, boxes leaving the map, scale_depth
// 1.024, varying coordinate maps).
TEST_F(EngineParity, RoiStageAndDecodingMatch) {
  MONOLSS_REQUIRE_SHARED();
  const std::vector<Peak> peaks = OfficialPeaks();
  const std::vector<float> feature = Values("neck_feature"), calib = Values("calib_P2");
  const std::vector<float> range = Values("coord_range"), ratio = Values("bbox_downsample_ratio");
  ImageFrame frame;
  std::copy_n(calib.begin(), 12, frame.p2.begin());
  frame.coord_range = {range[0], range[1], range[2], range[3]};
  for (const std::string prefix : {"", "synth_"}) {
    SCOPED_TRACE(prefix.empty() ? "real" : "synthetic");
    const std::vector<float> offset = Values(prefix + "offset_2d"), size = Values(prefix + "size_2d");
    std::vector<RoiCandidate> candidates;
    for (const Peak& p : peaks) {
      candidates.push_back({p.cell, p.cls, {offset[p.cell], offset[kH * kW + p.cell]},
                            {size[p.cell], size[kH * kW + p.cell]}});
    }
    const RoiTensors rois = BuildRoiTensors(feature.data(), kH, kW, candidates, frame);
    EXPECT_TRUE(
        AllClose(prefix + "roi_boxes", rois.boxes, Values(prefix + "roi_boxes"), 1e-6, 1e-6));
    EXPECT_TRUE(AllClose(prefix + "roi_feature", rois.features, Values(prefix + "roi_feature"),
                         1e-4, 1e-4));
    EXPECT_TRUE(AllClose(prefix + "scale_depth_recomputed", rois.scale_depth,
                         Values(prefix + "scale_depth_recomputed"), 1e-6, 1e-6));
    const std::vector<RoiHeadOutputs> heads = network_->roi_heads().Run(rois.features.data(), 50);
    std::vector<float> depth_all, rows;
    std::vector<int64_t> argmax;
    for (size_t i = 0; i < heads.size(); ++i) {
      std::array<float, kRoiCells> depth;
      for (int j = 0; j < kRoiCells; ++j) depth[j] = std::exp(-heads[i].vis_depth_raw[j]) * rois.scale_depth[i];
      depth_all.insert(depth_all.end(), depth.begin(), depth.end());
      argmax.push_back(AttentionArgmax(heads[i].attention.data()));
      DetRowInputs in{peaks[i].cls, peaks[i].score, peaks[i].x, peaks[i].y, candidates[i].offset_2d.data(),
                      candidates[i].size_2d.data(), heads[i].heading.data(), heads[i].size_3d.data(),
                      heads[i].offset_3d.data(), depth.data(), heads[i].vis_depth_uncer.data(),
                      heads[i].attention.data()};
      const DetRow row = ExtractDetRow(in);
      rows.insert(rows.end(), row.begin(), row.end());
    }
    EXPECT_TRUE(
        AllClose(prefix + "vis_depth", depth_all, Values(prefix + "vis_depth"), 1e-4, 1e-4));
    // The LSS cell whose depth decoding takes: where the official logits are a near-tie, our
    // float rounding may choose the other cell, and the depth-dependent columns of that row are
    // not compared.
    std::vector<float> attention;
    for (const RoiHeadOutputs& h : heads)
      attention.insert(attention.end(), h.attention.begin(), h.attention.end());
    const std::vector<float> official_attention = Values(prefix + "attention_map");
    ASSERT_TRUE(
        AllClose(prefix + "attention_map", attention, official_attention, 0, kAttentionTol));
    if (prefix.empty()) {  // the official argmax itself equals the one of the official logits
      const std::vector<float> official_argmax = Values("attention_argmax");
      for (int i = 0; i < 50; ++i) {
        EXPECT_EQ(AttentionArgmax(official_attention.data() + i * 49), official_argmax[i]);
      }
    }
    std::vector<bool> near_tie;
    EXPECT_TRUE(CompareArgmax(prefix + "attention argmax", argmax, official_attention, kRoiCells,
                              kAttentionTol, &near_tie)
                    .Check(kMaxNearTieFraction));
    std::vector<float> want_rows = Values(prefix + "dets_raw");
    const FixtureTensor want = Ref(prefix + "decoded_thr0");
    std::vector<float> want_decoded = want.values;
    std::vector<float> got_decoded;
    for (int i = 0; i < 50; ++i) {
      DetRow row;
      std::copy_n(rows.begin() + i * 37, 37, row.begin());
      const auto b = DecodeDetRow(row, frame.p2, ratio[0], ratio[1], 0.0, DetectorOptions().class_mean_sizes);
      ASSERT_TRUE(b.has_value()) << i;
      const double values[14] = {double(b->cls), b->alpha, b->x1, b->y1, b->x2, b->y2, b->h, b->w, b->l,
                                 b->x, b->y, b->z, b->ry, b->score};
      for (double v : values) got_decoded.push_back(static_cast<float>(v));
      if (near_tie[i] && argmax[i] != AttentionArgmax(official_attention.data() + i * 49)) {
        rows[i * 37 + 35] = want_rows[i * 37 + 35] = 0;  // the depth
        for (int c : {9, 10, 11, 12})
          got_decoded[i * 14 + c] = want_decoded[i * 14 + c] = 0;  // x, y, z, ry
      }
    }
    EXPECT_TRUE(AllClose(prefix + "dets_raw", rows, want_rows, 1e-4, 1e-4));
    EXPECT_TRUE(AllClose(prefix + "decoded_thr0", got_decoded, want_decoded, 2e-7,
                         1e-4));  // both rounded to float here
  }
}

TEST(RoiAlign, MatchesTorchvisionLegacyOnEveryKindOfBox) {
  MONOLSS_REQUIRE_SHARED();
  const FixtureFile file("roi_align_case.pt");
  const FixtureTensor feature = file.Get("feature"), boxes = file.Get("boxes"), want = file.Get("output");
  const std::vector<float> kind = file.Get("box_kind").values;
  const FeatureShape shape{feature.sizes[0], feature.sizes[1], feature.sizes[2], feature.sizes[3]};
  std::vector<float> out(want.values.size());
  RoiAlignForward<float>(feature.values.data(), shape, boxes.values.data(), boxes.sizes[0], 7, out.data());
  const size_t per_box = out.size() / boxes.sizes[0];
  for (int64_t i = 0; i < boxes.sizes[0]; ++i) {
    const std::vector<float> got(out.begin() + i * per_box, out.begin() + (i + 1) * per_box);
    const std::vector<float> exp(want.values.begin() + i * per_box, want.values.begin() + (i + 1) * per_box);
    EXPECT_TRUE(AllClose("roi_align box " + std::to_string(i), got, exp, 1e-5, 1e-6))
        << "box " << i << " kind " << kind[i];
  }
}

TEST(RoiAlign, BackwardMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  const FeatureShape shape{2, 3, 9, 11};
  std::vector<double> feature(2 * 3 * 9 * 11), weights(5 * 3 * 49);
  for (double& v : feature) v = normal(rng);
  for (double& v : weights) v = normal(rng);
  const std::vector<double> boxes = {0.0, 1.2, 0.7, 8.9, 6.1,    // inside
                                     1.0, -2.0, -1.5, 4.0, 3.0,  // partly outside
                                     1.0, 3.3, 2.2, 3.5, 2.4,    // tiny
                                     0.0, 6.0, 5.0, 2.0, 1.0,    // inverted
                                     0.0, 0.5, 0.5, 10.8, 8.9};  // overlapping the first
  const auto loss = [&](const std::vector<double>& f) {
    std::vector<double> out(weights.size());
    RoiAlignForward<double>(f.data(), shape, boxes.data(), 5, 7, out.data());
    double sum = 0;
    for (size_t i = 0; i < out.size(); ++i) sum += out[i] * weights[i];
    return sum;
  };
  std::vector<double> grad(feature.size(), 0.0);
  RoiAlignBackward<double>(weights.data(), shape, boxes.data(), 5, 7, grad.data());
  double total = 0;
  for (double g : grad) total += std::abs(g);
  EXPECT_GT(total, 1.0);
  // RoIAlign is linear in the feature: central differences are exact up to rounding.
  for (int k = 0; k < 60; ++k) {
    const size_t at = (k * 37) % feature.size();
    std::vector<double> plus = feature, minus = feature;
    plus[at] += 1e-3;
    minus[at] -= 1e-3;
    EXPECT_NEAR(grad[at], (loss(plus) - loss(minus)) / 2e-3, 1e-8) << at;
  }
}

TEST(RoiAlign, DegenerateBoxesSampleNothing) {
  const std::vector<float> feature(1 * 2 * 4 * 4, 1.f);
  const float nan = std::nanf("");
  const std::vector<float> boxes = {0, nan, 0, 2, 2, 0, 0, 0, INFINITY, 2};
  std::vector<float> out(2 * 2 * 49, -1.f);
  RoiAlignForward<float>(feature.data(), {1, 2, 4, 4}, boxes.data(), 2, 7, out.data());
  for (float v : out) EXPECT_TRUE(std::isfinite(v));
}

TEST_F(EngineParity, ForeignCheckpointsAreReportedByName) {
  MONOLSS_REQUIRE_SHARED();
  const torchio::TorchFile wrong = torchio::ReadTorchFile(FixturePath("pickle_features_zip.pth"));
  try {
    Network net(wrong, "pickle_features_zip.pth", 64, 64);
    FAIL() << "loaded a foreign checkpoint";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("pickle_features_zip.pth: the checkpoint does not match"), std::string::npos) << what;
    EXPECT_NE(what.find("missing (374)"), std::string::npos) << what;  // every tensor of MonoLSS
    EXPECT_NE(what.find("unexpected"), std::string::npos) << what;
    EXPECT_NE(what.find("conv.weight"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace monolss::detect
