#include "monolss/core/detection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <utility>

#include "monolss/core/error.h"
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

// A NaN box (from weights whose activations overflow) is an error, never a result line, and
// nothing of the frame is written.
TEST(Detection, NonFiniteDetectionsAreNeverWritten) {
  testing::ScratchDir dir;
  Detection nan_z = MakeDetection(0.9, true);
  nan_z.object.box3d.z = std::nan("");
  Detection inf_sample = MakeDetection(0.5, true);
  inf_sample.samples->sigma[7] = INFINITY;
  for (const auto& [detection, field] :
       {std::pair{nan_z, "non-finite z"}, std::pair{inf_sample, "samples.sigma"}}) {
    try {
      WriteDetections(dir.path(), "000007", {MakeDetection(0.3, true), detection});
      FAIL() << "a non-finite detection was written";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("000007.txt: object 2"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/000007.txt"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/000007.json"));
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

namespace monolss {
namespace {

// Writes a good detection with its sidecar, then replaces `from` by `to` in the sidecar text.
std::string SidecarWith(const testing::ScratchDir& dir, const std::string& from,
                        const std::string& to) {
  WriteDetections(dir.path(), "000007", {MakeDetection(0.9, true)});
  const std::string path = dir.path() + "/000007.json";
  std::string text = testing::ReadFile(path);
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  dir.Write("000007.json", text);
  return dir.path() + "/000007.txt";
}

void ExpectSidecarError(const std::string& txt, const std::string& message) {
  try {
    ReadDetections(txt);
    ADD_FAILURE() << "no error for a sidecar that should give: " << message;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("000007.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(Detection, BadSidecarValuesAreErrorsNamingFileAndField) {
  testing::ScratchDir dir;
  ExpectSidecarError(SidecarWith(dir, "\"depth_sigma\":0.9", "\"depth_sigma\":null"), "depth_sigma");
  ExpectSidecarError(SidecarWith(dir, "\"depth_sigma\":0.9", "\"depth_sigma\":-3"),
                     "depth_sigma must be > 0");
  ExpectSidecarError(SidecarWith(dir, "\"depth_sigma\":0.9,", ""), "depth_sigma");
  ExpectSidecarError(SidecarWith(dir, "\"depth\":21.3", "\"depth\":0"), "depth must be > 0");
  ExpectSidecarError(SidecarWith(dir, "\"sigma\":[1.0,", "\"sigma\":[0.0,"),
                     "sample 1: sigma must be > 0");
  ExpectSidecarError(SidecarWith(dir, "\"depth\":[20.0,", "\"depth\":[NaN,"), "not valid JSON");
  ExpectSidecarError(SidecarWith(dir, "\"depth\":[20.0,", "\"depth\":[null,"),
                     "object 1: samples.depth value 1 must be a number");
  ExpectSidecarError(SidecarWith(dir, "\"line\":1", "\"line\":\"1\""), "object 1: does not describe line 1");
  ExpectSidecarError(SidecarWith(dir, "\"selection\":[", "\"selection\":7,\"x\":["), "samples.selection must be a list");
  ExpectSidecarError(SidecarWith(dir, "\"objects\":[", "\"objects\":7,\"x\":["), "objects must be a list");
}

TEST(Detection, ASidecarOfAnotherFrameIsRefused) {
  testing::ScratchDir dir;
  ExpectSidecarError(SidecarWith(dir, "\"frame\":\"000007\"", "\"frame\":\"000008\""),
                     "frame is \"000008\", but it belongs to");
  ExpectSidecarError(SidecarWith(dir, "\"frame\":\"000007\",", ""), "missing field frame");
}

TEST(Detection, JsonErrorsAreTranslatedNotPassedOn) {
  testing::ScratchDir dir;
  WriteDetections(dir.path(), "000007", {MakeDetection(0.9, true)});
  dir.Write("000007.json", "{\"schema\": \"monolss.detections/1\",\n \"frame\": }");
  try {
    ReadDetections(dir.path() + "/000007.txt");
    FAIL();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("000007.json: not valid JSON (parse error at line 2"), std::string::npos) << message;
    EXPECT_EQ(message.find("json.exception"), std::string::npos) << message;
  }
}

TEST(Detection, AByteOrderMarkBeforeTheFirstResultLineLosesNothing) {
  testing::ScratchDir dir;
  const std::string line = "Car -1 -1 0.5 10 20 110 80 1.5 1.6 3.9 2 1.7 33.5 0.4 0.7\n";
  const std::string path = dir.Write("000003.txt", "\xEF\xBB\xBF" + line + line);
  EXPECT_EQ(ReadDetections(path).size(), 2u);
}

}  // namespace
}  // namespace monolss
