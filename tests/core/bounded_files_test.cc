// Reading files from anyone: bounded text reads that refuse what is not a regular file, one
// reader/writer of image_sizes.txt with one order of fallbacks, YAML keys given twice, and P2
// from memory with a file's checks.
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include <gtest/gtest.h>

#include "monolss/core/calibration.h"
#include "monolss/core/camera.h"
#include "monolss/core/error.h"
#include "monolss/core/image_io.h"
#include "monolss/core/image_sizes.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/text_fields.h"
#include "monolss/core/yaml_keys.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

using testing::ErrorMessageOf;

TEST(ReadTextFile, RefusesWhatIsNotARegularFileAndWhatIsTooLarge) {
  testing::ScratchDir dir;
  EXPECT_EQ(ReadTextFile(dir.Write("a.txt", "abc")), "abc");
  EXPECT_NE(ErrorMessageOf([&] { ReadTextFile(dir.path()); }).find("a directory, not a file"), std::string::npos);
  const std::string fifo = dir.path() + "/fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // Opening a FIFO would block until a writer comes: refused from its type, at once.
  EXPECT_NE(ErrorMessageOf([&] { ReadTextFile(fifo); }).find("fifo: not a regular file"), std::string::npos);
  EXPECT_NE(ErrorMessageOf([&] { ReadTextFile("/dev/zero"); }).find("/dev/zero: not a regular file"), std::string::npos);
  const std::string big = dir.Write("big.txt", std::string(5000, 'x'));
  EXPECT_EQ(ReadTextFile(big, 5000).size(), 5000u);
  EXPECT_NE(ErrorMessageOf([&] { ReadTextFile(big, 4096); }).find("big.txt: larger than 4 kB"), std::string::npos);
  // A camera file is bounded far below the default.
  const std::string huge_yaml = dir.Write("camera.yaml", std::string(2 << 20, '#'));
  EXPECT_NE(ErrorMessageOf([&] { ReadCameraFile(huge_yaml); }).find("larger than 1024 kB"), std::string::npos);
}

TEST(ReadImage, AnImageOverThePixelBudgetIsRefusedFromItsHeader) {
  testing::ScratchDir dir;
  const std::string path = dir.path() + "/a.png";
  WriteImage(path, cv::Mat(40, 50, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_EQ(ReadImage(path, 2000).cols, 50);
  EXPECT_NE(ErrorMessageOf([&] { ReadImage(path, 1999); }).find("a.png: the image is 50 x 40 = 2000 pixels, more than the 1999"),
            std::string::npos);
}

TEST(ImageSizes, WrittenAsReadAndLookedUpInOneOrder) {
  testing::ScratchDir dir;
  const std::string text = FormatImageSizes({{"000007", {1242, 375}}, {"000002", {1224, 370}}});
  EXPECT_EQ(text, "000007 1242 375\n000002 1224 370\n");  // in the order given
  const std::string path = dir.Write("sizes.txt", text);
  const ImageSizes sizes = ReadImageSizes(path);
  EXPECT_EQ(sizes.at("000007"), ImageSize(1242, 375));
  // Without a root: the sizes file alone; a frame it lacks is an error naming the file.
  EXPECT_EQ(FrameSize(nullptr, "000002", sizes, path), ImageSize(1224, 370));
  EXPECT_NE(ErrorMessageOf([&] { FrameSize(nullptr, "000009", sizes, path); }).find("frame 000009: no image and no entry in " + path),
            std::string::npos);
  // With a root, the image's header wins over the sizes file.
  const std::string root = dir.path() + "/kitti";
  std::filesystem::create_directories(root + "/training/image_2");
  WriteImage(root + "/training/image_2/000007.png", cv::Mat(20, 30, CV_8UC3, cv::Scalar(1, 2, 3)));
  const KittiRoot kitti(root);
  EXPECT_EQ(kitti.ImageSizesPath(), root + "/training/image_sizes.txt");
  EXPECT_EQ(FrameSize(&kitti, "000007", sizes, path), ImageSize(30, 20));
  EXPECT_EQ(FrameSize(&kitti, "000002", sizes, path), ImageSize(1224, 370));
}

TEST(YamlKeys, AKeyGivenTwiceIsRefusedAtAnyDepth) {
  EXPECT_NO_THROW(CheckYamlKeysUnique("a: 1\nb: {x: 1, y: 2}\nc: [1, 2]\n", "ok.yaml"));
  EXPECT_NE(ErrorMessageOf([] { CheckYamlKeysUnique("a: 1\nb: 2\na: 3\n", "top.yaml"); }).find("top.yaml:3: field key: 'a' is given twice"),
            std::string::npos);
  EXPECT_NE(ErrorMessageOf([] { CheckYamlKeysUnique("s:\n  - {k: 1, k: 2}\n", "deep.yaml"); }).find("deep.yaml:2"),
            std::string::npos);
  EXPECT_NO_THROW(CheckYamlKeysUnique("[unclosed", "bad.yaml"));  // left to the caller's parser
  // The camera reader refuses it, not only the helper.
  testing::ScratchDir dir;
  const std::string yaml = dir.Write("c.yaml", "camera_matrix:\n  data: [900, 0, 600, 0, 900, 180, 0, 0, 1]\n"
                                               "camera_matrix:\n  data: [700, 0, 600, 0, 700, 180, 0, 0, 1]\n");
  EXPECT_NE(ErrorMessageOf([&] { ReadCameraFile(yaml); }).find("'camera_matrix' is given twice"), std::string::npos);
}

TEST(Calibration, P2FromMemoryGetsTheFileChecks) {
  ProjectionMatrix P2;
  P2 << 721.5377, 0, 609.5593, 44.85728, 0, 721.5377, 172.854, 0.2163791, 0, 0, 1, 0.002745884;
  const Calibration calib = CalibrationFromP2(P2, "P2");
  EXPECT_TRUE(calib.has_P[2]);
  EXPECT_EQ(calib.P2(), P2);
  ProjectionMatrix bad = P2;
  bad(0, 0) = 0;
  EXPECT_NE(ErrorMessageOf([&] { CalibrationFromP2(bad, "frames[0]['P2']"); }).find("focal lengths"), std::string::npos);
  bad = P2;
  bad(1, 2) = std::nan("");
  EXPECT_NE(ErrorMessageOf([&] { CalibrationFromP2(bad, "P2"); }).find("value 7 is not finite"), std::string::npos);
}

}  // namespace
}  // namespace monolss
