#include "monolss/core/split.h"

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "monolss/core/kitti_root.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

TEST(Split, LastLineWithoutNewlineCrlfAndBlankLines) {
  EXPECT_EQ(ParseSplit("000001\r\n\n000003\n000007", "s.txt"),
            (std::vector<std::string>{"000001", "000003", "000007"}));
  EXPECT_TRUE(ParseSplit("", "s.txt").empty());
}

TEST(Split, BadIdsAreErrorsWithLine) {
  try {
    ParseSplit("000001\n00x002\n", "s.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("s.txt:2: field id: '00x002'"), std::string::npos);
  }
  EXPECT_THROW(ParseSplit("000001\n000001\n", "s.txt"), Error);
  EXPECT_THROW(ParseSplit("000001 000002\n", "s.txt"), Error);
}

TEST(Split, ResolvesNamesInTheRootAndPaths) {
  testing::ScratchDir dir;
  dir.Write("ImageSets/val.txt", "000002\n");
  const std::string other = dir.Write("my_split.txt", "000004");
  const KittiRoot root(dir.path());
  EXPECT_EQ(root.ReadSplit("val"), std::vector<std::string>{"000002"});
  EXPECT_EQ(root.ReadSplit(other), std::vector<std::string>{"000004"});
  EXPECT_THROW(root.ReadSplit("train"), Error);
  EXPECT_THROW(KittiRoot(dir.path() + "/nope"), Error);
}

TEST(ImageSizes, ParsesAndRejectsBadLines) {
  testing::ScratchDir dir;
  const auto sizes = ReadImageSizes(dir.Write("s.txt", "000001 1242 375\r\n000002 1224 370"));
  EXPECT_EQ(sizes.at("000002"), std::make_pair(1224, 370));
  EXPECT_THROW(ReadImageSizes(dir.Write("b.txt", "000001 1242\n")), Error);
  try {
    ReadImageSizes(dir.Write("c.txt", "000001 1242 375\n000002 x 370\n"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("c.txt:2: field width: 'x'"), std::string::npos) << e.what();
  }
}

TEST(Split, RealKittiSplits) {
  MONOLSS_REQUIRE_SHARED();
  const KittiRoot root(testing::SharedDir() + "/kitti");
  EXPECT_EQ(root.ReadSplit("train").size(), 3712u);
  EXPECT_EQ(root.ReadSplit("val").size(), 3769u);
  EXPECT_EQ(root.ReadSplit("trainval").size(), 7481u);
  EXPECT_EQ(root.ReadSplit("test").size(), 7518u);
  EXPECT_EQ(root.ReadSplit("val_dev").size(), 1885u);
  EXPECT_EQ(ReadImageSizes(root.PartDir(KittiPart::kTraining) + "/image_sizes.txt").size(), 7481u);
}

}  // namespace
}  // namespace monolss
