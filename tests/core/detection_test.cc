#include "core/detection.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

Detection MakeDetection(double score, bool with_samples) {
  Detection d;
  d.object.type = "Car";
  d.object.truncated = -1;
  d.object.occluded = -1;
  d.object.alpha = 0.5;
  d.object.box = Box2D{10, 20, 110, 80};
  d.object.box3d = Box3D{1.5, 1.6, 3.9, 2.0, 1.7, 21.3, 0.4};
  d.object.score = score;
  d.depth = 21.3;
  d.depth_sigma = 0.9;
  if (with_samples) {
    DepthSamples s;
    for (int i = 0; i < kNumDepthSamples; ++i) {
      s.depth[i] = 20 + 0.05 * i;
      s.sigma[i] = 1 + 0.01 * i;
      s.selection[i] = 1.0 / kNumDepthSamples;
    }
    d.samples = s;
  }
  return d;
}

TEST(Detection, WriteThenReadRoundTripsWithSidecar) {
  testing::ScratchDir dir;
  WriteDetections(dir.path(), "000042", {MakeDetection(0.9, true), MakeDetection(0.3, false)});
  const std::vector<Detection> back = ReadDetections(dir.path() + "/000042.txt");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_DOUBLE_EQ(*back[0].object.score, 0.9);
  EXPECT_DOUBLE_EQ(back[0].depth_sigma, 0.9);
  ASSERT_TRUE(back[0].samples.has_value());
  EXPECT_DOUBLE_EQ(back[0].samples->depth[48], 20 + 0.05 * 48);
  EXPECT_FALSE(back[1].samples.has_value());
  EXPECT_EQ(SidecarPath("a/b/000042.txt"), "a/b/000042.json");
}

TEST(Detection, WithoutSidecarTheDepthIsTheBoxDepth) {
  testing::ScratchDir dir;
  const std::string path = dir.Write(
      "000001.txt", "Car -1 -1 0.5 10 20 110 80 1.5 1.6 3.9 2 1.7 33.5 0.4 0.7\n");
  const std::vector<Detection> d = ReadDetections(path);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_DOUBLE_EQ(d[0].depth, 33.5);
  EXPECT_LT(d[0].depth_sigma, 0);
}

TEST(Detection, AMismatchedSidecarIsAnError) {
  testing::ScratchDir dir;
  WriteDetections(dir.path(), "000001", {MakeDetection(0.9, true), MakeDetection(0.3, true)});
  dir.Write("000001.txt", "Car -1 -1 0.5 10 20 110 80 1.5 1.6 3.9 2 1.7 33.5 0.4 0.7\n");
  EXPECT_THROW(ReadDetections(dir.path() + "/000001.txt"), Error);
  dir.Write("000001.json", "{not json");
  try {
    ReadDetections(dir.path() + "/000001.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("000001.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace monolss
