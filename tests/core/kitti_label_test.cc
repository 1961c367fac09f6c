#include "monolss/core/kitti_label.h"

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

using testing::ScratchDir;

const char* kCarLine = "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57";

std::string ErrorOf(const std::string& text, LabelFormat format = LabelFormat::kGroundTruth) {
  try {
    ParseLabels(text, "f.txt", {format, false});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(KittiLabel, ParsesAllFifteenFields) {
  const auto objects = ParseLabels(kCarLine, "f.txt");
  ASSERT_EQ(objects.size(), 1u);
  const KittiObject& o = objects[0];
  EXPECT_EQ(o.type, "Car");
  EXPECT_EQ(o.occluded, 0);
  EXPECT_DOUBLE_EQ(o.alpha, 1.85);
  EXPECT_DOUBLE_EQ(o.box.x1, 387.63);
  EXPECT_DOUBLE_EQ(o.box.y2, 203.12);
  EXPECT_DOUBLE_EQ(o.box3d.h, 1.67);
  EXPECT_DOUBLE_EQ(o.box3d.w, 1.87);
  EXPECT_DOUBLE_EQ(o.box3d.l, 3.69);
  EXPECT_DOUBLE_EQ(o.box3d.x, -16.53);
  EXPECT_DOUBLE_EQ(o.box3d.z, 58.49);
  EXPECT_DOUBLE_EQ(o.box3d.ry, 1.57);
  EXPECT_FALSE(o.score.has_value());
}

TEST(KittiLabel, ToleratesCrlfTabsRunsOfBlanksAndBlankLines) {
  const std::string text = std::string("\r\n  ") + kCarLine + "\r\n\t\n" +
                           "Pedestrian\t0 1  0.1 1 2 3 4 1.7 0.6 0.8 1 1.6 10 0.2   \r\n";
  const auto objects = ParseLabels(text, "f.txt");
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[1].type, "Pedestrian");
  EXPECT_EQ(objects[1].occluded, 1);
  EXPECT_DOUBLE_EQ(objects[1].box3d.ry, 0.2);
}

TEST(KittiLabel, ResultLinesCarryTheScore) {
  const auto objects = ParseLabels(std::string(kCarLine) + " 0.8765", "r.txt",
                                   {LabelFormat::kResult, false});
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_DOUBLE_EQ(*objects[0].score, 0.8765);
}

TEST(KittiLabel, ResultFileOfFifteenFieldLinesIsReadAsLabelsWithScoreOne) {
  const auto objects = ParseLabels(std::string(kCarLine) + "\n" + kCarLine, "r.txt",
                                   {LabelFormat::kResult, false});
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_DOUBLE_EQ(*objects[1].score, 1.0);
}

TEST(KittiLabel, ResultFileMixingFieldCountsIsAnError) {
  const std::string error =
      ErrorOf(std::string(kCarLine) + " 0.5\n" + kCarLine + "\n", LabelFormat::kResult);
  EXPECT_NE(error.find("f.txt:2: found 15 fields, but earlier lines of this file have 16"),
            std::string::npos)
      << error;
}

TEST(KittiLabel, WrongFieldCountNamesFileAndLine) {
  const std::string error = ErrorOf(std::string(kCarLine) + "\nCar 0 0 1 2 3\n");
  EXPECT_NE(error.find("f.txt:2:"), std::string::npos) << error;
  EXPECT_NE(error.find("found 6"), std::string::npos) << error;
}

TEST(KittiLabel, NonNumericNanAndInfNameTheField) {
  std::string line = kCarLine;
  std::string bad = line;
  bad.replace(bad.find("387.63"), 6, "abc");
  std::string error = ErrorOf(bad);
  EXPECT_NE(error.find("f.txt:1: field 5 (x1): 'abc' is not a number"), std::string::npos)
      << error;
  bad = line;
  bad.replace(bad.find("58.49"), 5, "nan");
  error = ErrorOf(bad);
  EXPECT_NE(error.find("field 14 (z): 'nan' is not a finite number"), std::string::npos) << error;
  bad = line;
  bad.replace(bad.find("1.67"), 4, "-inf");
  EXPECT_NE(ErrorOf(bad).find("field 9 (h)"), std::string::npos);
  bad = line;
  bad.replace(bad.find("1.57"), 4, "1.5x");
  EXPECT_NE(ErrorOf(bad).find("field 15 (ry): '1.5x' is not a number"), std::string::npos);
}

TEST(KittiLabel, GroundTruthOcclusionMustBeAnInteger) {
  std::string bad = kCarLine;
  bad.replace(bad.find(" 0 "), 3, " 0.5 ");
  EXPECT_NE(ErrorOf(bad).find("field 3 (occluded): '0.5' is not an integer"), std::string::npos);
}

TEST(KittiLabel, DevkitPlaceholdersAreAccepted) {
  // DontCare lines and the -1 / -10 / -1000 "unused" values of KITTI's writeLabels.
  const auto objects = ParseLabels(
      "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10 1\n"
      "Car -1 -1 -10 100 100 200 200 -1 1.6 3.9 5 -1000 20 0 0.5\n",
      "r.txt", {LabelFormat::kResult, false});
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].type, "DontCare");
  EXPECT_DOUBLE_EQ(objects[1].box3d.y, -1000);
}

TEST(KittiLabel, LenientSkipsAndCountsBadLines) {
  LabelReadStats stats;
  const auto objects = ParseLabels(std::string(kCarLine) + "\nCar x\n" + kCarLine + "\nCar 1 nan",
                                   "f.txt", {LabelFormat::kGroundTruth, true}, &stats);
  EXPECT_EQ(objects.size(), 2u);
  EXPECT_EQ(stats.lines_read, 4);
  EXPECT_EQ(stats.lines_skipped, 2);
  EXPECT_NE(stats.first_problem.find("f.txt:2:"), std::string::npos);
}

TEST(KittiLabel, WriteThenReadRoundTrips) {
  ScratchDir dir;
  KittiObject o = ParseLabels(kCarLine, "f.txt")[0];
  o.score = 0.123456;
  WriteLabelFile(dir.path() + "/a.txt", {o, o}, 4);
  const auto back = ReadLabelFile(dir.path() + "/a.txt", {LabelFormat::kResult, false});
  ASSERT_EQ(back.size(), 2u);
  EXPECT_DOUBLE_EQ(back[0].box3d.z, 58.49);
  EXPECT_NEAR(*back[1].score, 0.123456, 5e-5);
  EXPECT_EQ(FormatLabelLine(ParseLabels(kCarLine, "f.txt")[0]), kCarLine);
}

TEST(KittiLabel, UnreadableFileIsAnErrorNamingIt) {
  ScratchDir dir;
  try {
    ReadLabelFile(dir.path() + "/missing.txt");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.txt"), std::string::npos);
  }
  EXPECT_THROW(ReadLabelFile(dir.path()), Error);  // a directory
}

TEST(KittiLabel, ReadsEveryRealTrainingLabel) {
  MONOLSS_REQUIRE_SHARED();
  const std::string dir = testing::SharedDir() + "/kitti/training/label_2";
  const std::vector<std::string> ids = ListLabelIds(dir);
  ASSERT_EQ(ids.size(), 7481u);
  size_t objects = 0, dontcare = 0;
  for (const std::string& id : ids) {
    for (const KittiObject& o : ReadLabelFile(dir + "/" + id + ".txt")) {
      ++objects;
      dontcare += o.type == "DontCare";
    }
  }
  EXPECT_EQ(objects, 51865u);  // KITTI's published object count incl. DontCare
  EXPECT_EQ(dontcare, 11295u);
}

}  // namespace
}  // namespace monolss

namespace monolss {
namespace {

TEST(KittiLabel, AsWrittenIsWhatAReaderOfTheFormattedLineSees) {
  KittiObject o;
  o.type = "Car";
  o.box = Box2D{10.123456, 20, 110.987654, 80};
  o.box3d = Box3D{1.5, 1.6, 3.9, 2.345678, 1.7, 21.333333, 0.4};
  o.score = 0.123456;
  const KittiObject two = AsWritten(o, 2), four = AsWritten(o, 4);
  EXPECT_DOUBLE_EQ(two.box3d.z, 21.33);
  EXPECT_DOUBLE_EQ(four.box3d.z, 21.3333);
  EXPECT_DOUBLE_EQ(two.box.x2, 110.99);
  EXPECT_DOUBLE_EQ(*two.score, 0.1235);
  o.score.reset();
  EXPECT_FALSE(AsWritten(o).score.has_value());
}

}  // namespace
}  // namespace monolss
