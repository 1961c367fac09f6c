// The preprocessing reproduces the official (PIL) network input byte for byte.
#include "monolss/nn/detect/preprocess.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "monolss/core/error.h"
#include "monolss/nn/detect/internal/vector_isa.h"
#include "monolss/nn/torchio/torch_file.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

cv::Mat ReadRgb(const std::string& id) {
  cv::Mat bgr = cv::imread(testing::SharedDir() + "/kitti/training/image_2/" + id + ".png",
                           cv::IMREAD_COLOR);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

TEST(Preprocess, MatchesPilByteForByteOnRealImages) {
  MONOLSS_REQUIRE_SHARED();
  for (const char* id : {"000001", "000002", "000004"}) {
    const torchio::TorchFile ref = torchio::ReadTorchFile(testing::SharedDir() + "/fixtures/monolss_reference/infer_" +
                                        std::string(id) + ".pt");
    const torchio::pickle::TensorRef& want = ref.root->Get("input_uint8_hwc")->tensor;
    const detect::Preprocessed p = detect::PreprocessForTest(ReadRgb(id));
    ASSERT_EQ(want.sizes, (std::vector<int64_t>{384, 1280, 3}));
    int64_t differing = 0, index = 0;
    for (int y = 0; y < 384; ++y) {
      for (int x = 0; x < 1280; ++x) {
        for (int c = 0; c < 3; ++c, ++index) {
          differing += p.rgb_u8.at<cv::Vec3b>(y, x)[c] != torchio::TensorElement(ref, want, index);
        }
      }
    }
    EXPECT_EQ(differing, 0) << id;
    const torchio::pickle::TensorRef& range = ref.root->Get("coord_range")->tensor;
    EXPECT_EQ(p.coord_range[2], torchio::TensorElement(ref, range, 2)) << id;
    EXPECT_DOUBLE_EQ(p.ratio_x, torchio::TensorElement(ref, ref.root->Get("bbox_downsample_ratio")->tensor, 0));
  }
}

TEST(Preprocess, NormalisedInputIsBitExact) {
  MONOLSS_REQUIRE_SHARED();
  const torchio::TorchFile ref =
      torchio::ReadTorchFile(testing::SharedDir() + "/fixtures/monolss_reference/infer_000001.pt");
  const torchio::pickle::TensorRef& want = ref.root->Get("input")->tensor;
  const detect::Preprocessed p = detect::PreprocessForTest(ReadRgb("000001"));
  ASSERT_EQ(static_cast<int64_t>(p.chw.size()), want.NumElements());
  int64_t differing = 0;
  for (int64_t i = 0; i < want.NumElements(); ++i) {
    differing += p.chw[i] != static_cast<float>(torchio::TensorElement(ref, want, i));
  }
  EXPECT_EQ(differing, 0);
}

TEST(Preprocess, SwapRedBlueIsOpenCvsBgrToRgb) {
  MONOLSS_REQUIRE_SHARED();
  const cv::Mat bgr = cv::imread(testing::SharedDir() + "/kitti/training/image_2/000001.png", cv::IMREAD_COLOR);
  const cv::Mat rgb = detect::SwapRedBlue(bgr);
  ASSERT_EQ(rgb.size(), bgr.size());
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(rgb, ReadRgb("000001"), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(detect::SwapRedBlue(rgb), bgr, cv::NORM_INF), 0);
  EXPECT_THROW(detect::SwapRedBlue(cv::Mat(4, 4, CV_8UC1)), Error);
}

TEST(Preprocess, OutsideTheSourceIsBlack) {
  // A 100x20 image scaled to 1280 wide is 256 rows tall, centred: rows above 64 are outside.
  cv::Mat image(20, 100, CV_8UC3, cv::Scalar(200, 100, 50));
  const detect::Preprocessed p = detect::PreprocessForTest(image);
  EXPECT_EQ(p.rgb_u8.at<cv::Vec3b>(383, 640), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(p.rgb_u8.at<cv::Vec3b>(10, 640), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(p.rgb_u8.at<cv::Vec3b>(192, 640), cv::Vec3b(200, 100, 50));
}

// The AVX2 resampling against the scalar one, byte for byte: random images (a region of a
// larger one too, whose rows are not contiguous) of sizes down to 2 x 1, through affines that
// shrink, enlarge, rotate, shear and shift them partly or wholly outside, and through sample
// maps of jittered positions, output widths that are not multiples of 4. Real images and PIL
// itself: MatchesPilByteForByteOnRealImages.
TEST(Preprocess, VectorResamplingIsTheScalarOneByteForByte) {
  if (!detect::CpuRuns(detect::VectorIsa::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2: one path only";
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const cv::Size sizes[] = {{2, 1}, {3, 2}, {5, 7}, {64, 48}, {1242, 375}};
  int cases = 0;
  for (const cv::Size size : sizes) {
    cv::Mat larger(size.height + 3, size.width + 5, CV_8UC3);
    cv::randu(larger, 0, 256);
    for (const cv::Mat& image : {larger(cv::Rect(0, 0, size.width, size.height)).clone(),
                                 larger(cv::Rect(2, 1, size.width, size.height))}) {
      for (int t = 0; t < 12; ++t) {
        const int out_width = 1 + static_cast<int>(std::fabs(u(rng)) * 130), out_height = 1 + t * 7;
        const double scale = std::exp(2 * u(rng)) * size.width / out_width, angle = t % 3 == 0 ? u(rng) : 0.0;
        const std::array<double, 6> a = {scale * std::cos(angle),
                                         scale * std::sin(angle) + (t % 4 == 1 ? 1e-17 : 0.0),
                                         size.width * (0.5 + 0.7 * u(rng)),
                                         -scale * std::sin(angle),
                                         scale * std::cos(angle) * (1 + 0.1 * u(rng)),
                                         size.height * (0.5 + 0.7 * u(rng))};
        const cv::Mat vector = detect::PilAffineBilinear(image, a, out_width, out_height, true);
        const cv::Mat scalar = detect::PilAffineBilinear(image, a, out_width, out_height, false);
        ASSERT_EQ(cv::norm(vector, scalar, cv::NORM_INF), 0)
            << size << " image, " << out_width << " x " << out_height << " output, case " << t;
        // A sample map of the same positions, jittered (as a lens's would be).
        cv::Mat map(out_height, out_width, CV_32FC2);
        for (int y = 0; y < out_height; ++y) {
          for (int x = 0; x < out_width; ++x) {
            const double xo = x + 0.5, yo = y + 0.5;
            map.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(a[0] * xo + a[1] * yo + a[2] + 0.3 * u(rng)),
                                                static_cast<float>(a[3] * xo + a[4] * yo + a[5] + 0.3 * u(rng)));
          }
        }
        ASSERT_EQ(cv::norm(detect::PilRemapBilinear(image, map, true), detect::PilRemapBilinear(image, map, false),
                           cv::NORM_INF),
                  0)
            << size << " image, " << out_width << " x " << out_height << " map, case " << t;
        ++cases;
      }
    }
  }
  // And the network's input of a KITTI-sized image at the official affine.
  cv::Mat kitti(375, 1242, CV_8UC3);
  cv::randu(kitti, 0, 256);
  const std::array<double, 6> official = detect::InverseAffine(621, 187.5, 1242);
  EXPECT_EQ(cv::norm(detect::PilAffineBilinear(kitti, official, 1280, 384, true),
                     detect::PilAffineBilinear(kitti, official, 1280, 384, false), cv::NORM_INF),
            0);
  EXPECT_EQ(cases, 120);
}

}  // namespace
}  // namespace monolss
