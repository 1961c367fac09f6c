// core/image_io against OpenCV's imgcodecs, the reference decoder: the same pixels for the
// KITTI PNGs and for the PNG and JPEG variants people have; clear errors for damaged files.
#include "monolss/core/image_io.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "monolss/core/error.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

using testing::ScratchDir;

void ExpectSamePixels(const cv::Mat& got, const cv::Mat& want, const std::string& what) {
  ASSERT_EQ(got.type(), CV_8UC3) << what;
  ASSERT_EQ(got.size(), want.size()) << what;
  EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0) << what;
}

TEST(ImageIo, ReadsTheKittiPngsLikeOpenCv) {
  MONOLSS_REQUIRE_SHARED();
  for (const char* id : {"000000", "000001", "000002", "000003", "000004", "000005"}) {
    const std::string path = testing::SharedDir() + "/kitti/training/image_2/" + id + ".png";
    const cv::Mat want = cv::imread(path, cv::IMREAD_COLOR);
    ExpectSamePixels(ReadImage(path), want, path);
    EXPECT_EQ(ReadImageSize(path), std::make_pair(want.cols, want.rows));
  }
}

TEST(ImageIo, ReadsGreyAlphaSixteenBitPngsAndJpegsLikeOpenCv) {
  ScratchDir dir;
  cv::Mat bgr(37, 53, CV_8UC3);
  cv::randu(bgr, 0, 255);
  cv::Mat grey, bgra, deep;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgr.convertTo(deep, CV_16UC3, 257.0);
  const std::vector<std::pair<std::string, cv::Mat>> cases = {
      {"colour.png", bgr}, {"grey.png", grey}, {"alpha.png", bgra}, {"deep.png", deep},
      {"colour.jpg", bgr}, {"grey.jpg", grey}};
  for (const auto& [name, image] : cases) {
    const std::string path = dir.path() + "/" + name;
    ASSERT_TRUE(cv::imwrite(path, image)) << name;
    ExpectSamePixels(ReadImage(path), cv::imread(path, cv::IMREAD_COLOR), name);
    EXPECT_EQ(ReadImageSize(path), std::make_pair(53, 37)) << name;
  }
}

TEST(ImageIo, WritesPngAndJpegThatOpenCvReads) {
  ScratchDir dir;
  cv::Mat bgr(40, 60, CV_8UC3, cv::Scalar(10, 120, 240));
  cv::rectangle(bgr, {5, 5, 20, 20}, cv::Scalar(200, 30, 90), -1);
  WriteImage(dir.path() + "/a.png", bgr);
  ExpectSamePixels(cv::imread(dir.path() + "/a.png"), bgr, "png");  // lossless
  WriteImage(dir.path() + "/a.jpg", bgr, 90);
  const cv::Mat jpeg = cv::imread(dir.path() + "/a.jpg");
  ASSERT_EQ(jpeg.size(), bgr.size());
  EXPECT_LT(cv::norm(jpeg, bgr, cv::NORM_L1) / bgr.total() / 3, 8.0);  // lossy (4:2:0 at sharp edges), but close
  ExpectSamePixels(ReadImage(dir.path() + "/a.jpg"), jpeg, "our JPEG decoder");
  EXPECT_THROW(WriteImage(dir.path() + "/a.bmp", bgr), Error);
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/a.bmp"));
}

TEST(ImageIo, DamagedAndForeignFilesAreErrorsNamingTheFile) {
  ScratchDir dir;
  cv::Mat bgr(64, 64, CV_8UC3);
  cv::randu(bgr, 0, 255);
  ASSERT_TRUE(cv::imwrite(dir.path() + "/whole.png", bgr));
  ASSERT_TRUE(cv::imwrite(dir.path() + "/whole.jpg", bgr));
  for (const std::string ext : {"png", "jpg"}) {
    const std::string bytes = testing::ReadFile(dir.path() + "/whole." + ext);
    const std::string cut = dir.Write("cut." + ext, bytes.substr(0, bytes.size() / 2));
    try {
      ReadImage(cut);
      FAIL() << "read a truncated " << ext;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(cut + ": cannot read the image"), std::string::npos) << e.what();
    }
  }
  const std::string text = dir.Write("notes.png", "not an image at all\n");
  EXPECT_THROW(ReadImage(text), Error);
  EXPECT_THROW(ReadImageSize(text), Error);
  EXPECT_THROW(ReadImage(dir.path() + "/missing.png"), Error);
}

}  // namespace
}  // namespace monolss
