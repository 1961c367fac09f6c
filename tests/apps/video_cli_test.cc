// `monolss detect` on one's own camera: a video made (with OpenCV's VideoWriter) from a rendered
// synthetic drive seen by a 640x240 camera of focal 600 px, through --video with --every and
// --max-frames, an annotated video as --viz, a truncated video (a clear error, the frames before
// it complete), and `monolss refine --sequence` on the video's detections without a KITTI root.
#include <filesystem>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "monolss/core/split.h"
#include "tests/apps/cli_support.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;
using testing::RunMonolss;

constexpr int kFrames = 12;
const char kCamera[] = "600,600,320,118";

std::string Weights() { return testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth"; }

// The drive, once per process: DIR/drive (a KITTI root) and DIR/drive.avi.
const std::string& DriveVideo() {
  static testing::ScratchDir dir;
  static const std::string video = [] {
    const std::string root = dir.path() + "/drive";
    const testing::RunResult r = RunMonolss("synth scenes --out " + root + " --frames " + std::to_string(kFrames) +
                                            " --sequence " + std::to_string(kFrames) + " --camera " + kCamera +
                                            " --size 640x240 --seed 5");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const std::string path = dir.path() + "/drive.avi";
    cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(640, 240));
    EXPECT_TRUE(writer.isOpened());
    for (int i = 0; i < kFrames; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "/%06d.png", i);
      writer.write(cv::imread(root + "/training/image_2" + name));
    }
    writer.release();
    return path;
  }();
  return video;
}

std::set<std::string> Files(const std::string& dir, const std::string& extension) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == extension) names.insert(entry.path().stem().string());
  }
  return names;
}

std::string Detect(const std::string& video, const std::string& out, const std::string& extra = "") {
  return "detect --weights " + Weights() + " --video " + video + " --intrinsics " + kCamera + " --out " + out +
         " --threshold 0.3 " + extra;
}

TEST(VideoCli, EveryFrameHasItsResultsCameraAndSize) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const testing::RunResult r = RunMonolss(Detect(DriveVideo(), dir.path() + "/out"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("in 12 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("virtual camera"), std::string::npos) << r.output;  // 600 px: not KITTI's 721.5
  std::set<std::string> ids;
  for (int i = 0; i < kFrames; ++i) ids.insert(FormatFrameId(i));
  ids.insert("camera");
  ids.insert("image_sizes");
  EXPECT_EQ(Files(dir.path() + "/out", ".txt"), ids);
  EXPECT_EQ(Files(dir.path() + "/out", ".json").size(), static_cast<size_t>(kFrames));
  const std::string sizes = testing::ReadFile(dir.path() + "/out/image_sizes.txt");
  EXPECT_EQ(sizes.substr(0, 15), "000000 640 240\n");
  EXPECT_NE(testing::ReadFile(dir.path() + "/out/camera.txt").find("P2: 6.000000000000e+02 0.000000000000e+00 3.200000000000e+02"),
            std::string::npos);

  // refine --sequence reads the camera and the sizes the run wrote: one ground plane per video.
  const testing::RunResult refined = RunMonolss("refine --det-dir " + dir.path() + "/out --sequence --out " + dir.path() + "/refined");
  ASSERT_EQ(refined.exit_code, 0) << refined.output;
  EXPECT_EQ(Files(dir.path() + "/refined", ".txt").size(), static_cast<size_t>(kFrames));
}

TEST(VideoCli, EveryAndMaxFramesPickFramesByTheirIndex) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  ASSERT_EQ(RunMonolss(Detect(DriveVideo(), dir.path() + "/a", "--every 5")).exit_code, 0);
  EXPECT_EQ(Files(dir.path() + "/a", ".json"), (std::set<std::string>{"000000", "000005", "000010"}));
  ASSERT_EQ(RunMonolss(Detect(DriveVideo(), dir.path() + "/b", "--every 4 --max-frames 2")).exit_code, 0);
  EXPECT_EQ(Files(dir.path() + "/b", ".json"), (std::set<std::string>{"000000", "000004"}));
}

TEST(VideoCli, VizAsAnAnnotatedVideo) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const std::string viz = dir.path() + "/boxes.avi";
  const testing::RunResult r = RunMonolss(Detect(DriveVideo(), dir.path() + "/out", "--max-frames 3 --viz " + viz));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  cv::VideoCapture capture(viz, cv::CAP_FFMPEG);
  ASSERT_TRUE(capture.isOpened());
  int frames = 0, width = 0;
  for (cv::Mat frame; capture.read(frame); ++frames) width = frame.cols;
  EXPECT_EQ(frames, 3);
  EXPECT_GT(width, 640);  // the panel: image, bird's-eye view, LSS maps
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

TEST(VideoCli, TruncatedVideoIsAClearErrorAndKeepsTheFramesBeforeIt) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const std::string bytes = testing::ReadFile(DriveVideo());
  const std::string cut = dir.Write("cut.avi", bytes.substr(0, bytes.size() * 6 / 10));
  const testing::RunResult r = RunMonolss(Detect(cut, dir.path() + "/out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cut.avi: the video ends at frame "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("but its header declares 12 frames (a truncated or damaged file)"), std::string::npos) << r.output;
  const std::set<std::string> results = Files(dir.path() + "/out", ".json");
  EXPECT_GE(results.size(), 3u);
  EXPECT_LT(results.size(), static_cast<size_t>(kFrames));
  for (const std::string& id : results) EXPECT_TRUE(fs::exists(dir.path() + "/out/" + id + ".txt")) << id;
  EXPECT_NE(r.output.find("the " + std::to_string(results.size()) + " frames before it were detected and written"),
            std::string::npos) << r.output;
}

TEST(VideoCli, ADamagedFrameIsAnErrorOrWithLenientACountedWarning) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  std::string bytes = testing::ReadFile(DriveVideo());
  // The JPEG of frame 5: its entropy-coded data overwritten in the middle.
  size_t frame = 0;
  for (int k = 0; k <= 5; ++k) frame = bytes.find("\xff\xd8", frame + 1);
  ASSERT_NE(frame, std::string::npos);
  for (size_t i = frame + 800; i < frame + 1200; ++i) bytes[i] = 0x55;
  const std::string damaged = dir.Write("damaged.avi", bytes);
  const testing::RunResult r = RunMonolss(Detect(damaged, dir.path() + "/out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("damaged.avi: frame 5 is damaged: FFmpeg could not decode it cleanly (mjpeg: "), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the 5 frames before it were detected and written"), std::string::npos) << r.output;
  EXPECT_EQ(Files(dir.path() + "/out", ".json").size(), 5u);
  EXPECT_EQ(r.output.find("[mjpeg @"), std::string::npos) << "FFmpeg's own log reached stderr:\n" << r.output;
  const testing::RunResult lenient = RunMonolss(Detect(damaged, dir.path() + "/out", "--lenient"));
  EXPECT_EQ(lenient.exit_code, 0) << lenient.output;
  EXPECT_NE(lenient.output.find("warning: 1 video frame(s) FFmpeg could not decode cleanly"), std::string::npos)
      << lenient.output;
  EXPECT_EQ(Files(dir.path() + "/out", ".json").size(), static_cast<size_t>(kFrames));
}

TEST(VideoCli, AVideoWithoutFramesIsRefusedAndWritesNothing) {
  MONOLSS_REQUIRE_SHARED();
  testing::ScratchDir dir;
  const std::string empty = dir.path() + "/empty.avi";
  cv::VideoWriter writer(empty, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(640, 240));
  ASSERT_TRUE(writer.isOpened());
  writer.release();
  const testing::RunResult r = RunMonolss(Detect(empty, dir.path() + "/out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("empty.avi: the video has no frames"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() + "/out")) << "an empty set was committed";
}

}  // namespace
}  // namespace monolss
