#include "monolss/core/submission.h"
#include "monolss/core/zip_writer.h"

#include <zip.h>

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "monolss/core/error.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

KittiObject Car() {
  KittiObject o;
  o.type = "Car";
  o.truncated = -1, o.occluded = -1, o.alpha = 0.3;
  o.box = Box2D{100, 150, 200, 220};
  o.box3d = Box3D{1.5, 1.6, 3.9, 2.0, 1.7, 20.0, 0.5};
  o.score = 0.87654;
  return o;
}

TEST(Submission, ValidObjectsPassAndEachRuleIsChecked) {
  EXPECT_EQ(ValidateSubmissionObject(Car(), 1242, 375), "");
  KittiObject o = Car();
  o.type = "DontCare";
  EXPECT_NE(ValidateSubmissionObject(o).find("not a KITTI class"), std::string::npos);
  o = Car(), o.box.x2 = 100;
  EXPECT_NE(ValidateSubmissionObject(o).find("x1 >= x2"), std::string::npos);
  o = Car(), o.box.x2 = 1300;
  EXPECT_NE(ValidateSubmissionObject(o, 1242, 375).find("outside"), std::string::npos);
  o = Car(), o.box3d.z = -1;
  EXPECT_NE(ValidateSubmissionObject(o).find("z must be positive"), std::string::npos);
  o = Car(), o.box3d.l = 0;
  EXPECT_NE(ValidateSubmissionObject(o).find("dimensions"), std::string::npos);
  o = Car(), o.box3d.ry = std::nan("");
  EXPECT_NE(ValidateSubmissionObject(o).find("not finite"), std::string::npos);
  o = Car(), o.score.reset();
  EXPECT_NE(ValidateSubmissionObject(o).find("score"), std::string::npos);
}

TEST(Submission, LinesAreClippedFormattedAndCheckedAsWritten) {
  KittiObject o = Car();
  o.box.x1 = -20, o.box.x2 = 1300;
  std::string reason;
  const auto line = SubmissionLine(o, 1242, 375, &reason);
  ASSERT_TRUE(line) << reason;
  EXPECT_EQ(*line, "Car -1.00 -1 0.30 0.00 150.00 1241.00 220.00 1.50 1.60 3.90 2.00 1.70 20.00 0.50 0.8765");
  // Entirely left of the image: nothing remains after clipping.
  o = Car(), o.box.x1 = -50, o.box.x2 = -10;
  EXPECT_FALSE(SubmissionLine(o, 1242, 375, &reason));
  EXPECT_NE(reason.find("x1 >= x2"), std::string::npos);
  // A box narrower than the 2 written decimals collapses to x1 == x2 and is dropped.
  o = Car(), o.box.x1 = 10.001, o.box.x2 = 10.003;
  EXPECT_FALSE(SubmissionLine(o, 1242, 375, &reason));
  o = Car(), o.score = std::nan("");
  EXPECT_FALSE(SubmissionLine(o, 1242, 375, &reason));
  EXPECT_NE(reason.find("not finite"), std::string::npos);
}

TEST(Submission, TextChecksNameTheLineAndTheProblem) {
  const std::string good = "Car -1 -1 0.30 0.00 150.00 1241.00 220.00 1.50 1.60 3.90 2.00 1.70 20.00 0.50 0.8765\n";
  EXPECT_TRUE(CheckSubmissionText(good + good, "000001.txt").empty());
  EXPECT_TRUE(CheckSubmissionText("", "000001.txt").empty());
  auto problems = CheckSubmissionText(good + "Car -1 -1 0.30 0 150 1241 220 1.5 1.6 3.9 2 1.7 20 0.5\n", "000001.txt");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(FormatProblem(problems[0]), "000001.txt:2: 15 fields, expected 16");
  problems = CheckSubmissionText("Car -1 -1 0.30 0 150 1241 220 1.5 1.6 3.9 2 1.7 nan 0.5 0.9\n", "000002.txt");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].message.find("field 14 (z)"), std::string::npos) << problems[0].message;
  problems = CheckSubmissionText("Bus -1 -1 0.30 0 150 1241 220 1.5 1.6 3.9 2 1.7 20 0.5 0.9\n\n", "000003.txt");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].message.find("not a KITTI class"), std::string::npos);
}

// Writes a zip with the given (name, contents) entries, for archives from other sources.
void WriteZip(const std::string& path, const std::vector<std::pair<std::string, std::string>>& entries) {
  int error = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  ASSERT_NE(z, nullptr);
  for (const auto& [name, text] : entries) {
    if (!name.empty() && name.back() == '/') {
      zip_dir_add(z, name.c_str(), 0);
      continue;
    }
    zip_source_t* s = zip_source_buffer(z, text.data(), text.size(), 0);
    ASSERT_GE(zip_file_add(z, name.c_str(), s, 0), 0);
  }
  ASSERT_EQ(zip_close(z), 0);
}

class SubmissionArchive : public ::testing::Test {
 protected:
  const std::vector<std::string> ids = {"000000", "000001", "000002"};
  const std::string line =
      "Car -1 -1 0.30 0.00 150.00 1241.00 220.00 1.50 1.60 3.90 2.00 1.70 20.00 0.50 0.8765\n";
  testing::ScratchDir dir;
  void SetUp() override {
    for (const std::string& id : ids) dir.Write("work/" + id + ".txt", id == "000001" ? "" : line);
  }
  std::string Messages(const std::vector<SubmissionProblem>& problems) {
    std::string all;
    for (const auto& p : problems) all += FormatProblem(p) + "\n";
    return all;
  }
};

TEST_F(SubmissionArchive, WrittenArchivesAreCheckedAndReproducible) {
  const std::string a = dir.path() + "/a.zip", b = dir.path() + "/b.zip";
  WriteSubmissionZip(a, ids, dir.path() + "/work");
  WriteSubmissionZip(b, ids, dir.path() + "/work");
  EXPECT_TRUE(CheckSubmissionZip(a, ids).empty()) << Messages(CheckSubmissionZip(a, ids));
  EXPECT_EQ(testing::ReadFile(a), testing::ReadFile(b));
  // A failed write leaves the existing archive as it was, and no temporary file.
  const std::string before = testing::ReadFile(a);
  EXPECT_THROW(WriteSubmissionZip(a, {"000000", "000009"}, dir.path() + "/work"), Error);
  EXPECT_EQ(testing::ReadFile(a), before);
  // An archive that would not pass the check (a damaged work file) does not replace it either.
  dir.Write("work/000002.txt", "Car 0 0 0 1 2 3\n");
  try {
    WriteSubmissionZip(a, ids, dir.path() + "/work");
    FAIL() << "an invalid archive was written";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not written, the archive would be invalid: 000002.txt:1:"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(testing::ReadFile(a), before);
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_EQ(e.path().string().find(".unchecked"), std::string::npos) << e.path();
  }
}

// A member whose bytes changed after the archive was written fails its CRC, even when its text
// still parses (libzip checks the CRC only when a read runs past the member's end).
TEST_F(SubmissionArchive, DamagedMembersFailTheirCrc) {
  const std::string stored = dir.path() + "/stored.zip";
  WriteZipAtomically(stored, {{"000000.txt", line, false}, {"000001.txt", "", false}, {"000002.txt", line, false}});
  ASSERT_TRUE(CheckSubmissionZip(stored, ids).empty()) << Messages(CheckSubmissionZip(stored, ids));
  std::string bytes = testing::ReadFile(stored);
  const size_t at = bytes.find(line);
  ASSERT_NE(at, std::string::npos);
  bytes[at] = bytes[at] == 'C' ? 'D' : 'C';  // "Car" becomes "Dar" or the like: text still splits
  const std::string damaged = dir.Write("damaged.zip", bytes);
  EXPECT_NE(Messages(CheckSubmissionZip(damaged, ids)).find("000000.txt: fails its CRC check"), std::string::npos)
      << Messages(CheckSubmissionZip(damaged, ids));
  // Compressed members: a changed byte is a CRC or decompression failure, never a pass.
  const std::string deflated = dir.path() + "/deflated.zip";
  WriteSubmissionZip(deflated, ids, dir.path() + "/work");
  std::string packed = testing::ReadFile(deflated);
  packed[30 + std::string("000000.txt").size() + 2] ^= 0x10;  // inside the first member's data
  EXPECT_FALSE(CheckSubmissionZip(dir.Write("deflated_damaged.zip", packed), ids).empty());
}

TEST_F(SubmissionArchive, BadArchivesAreRejectedWithTheRightMessage) {
  const std::string z = dir.path() + "/bad.zip";
  WriteZip(z, {{"data/", ""}, {"data/000000.txt", line}, {"000001.txt", ""}, {"000002.txt", line}});
  EXPECT_NE(Messages(CheckSubmissionZip(z, ids)).find("data/000000.txt: inside a folder"), std::string::npos)
      << Messages(CheckSubmissionZip(z, ids));
  EXPECT_NE(Messages(CheckSubmissionZip(z, ids)).find("1 expected file(s) missing: 000000.txt"), std::string::npos);
  WriteZip(z, {{"000000.txt", line}, {"000002.txt", line}});
  EXPECT_NE(Messages(CheckSubmissionZip(z, ids)).find("missing: 000001.txt"), std::string::npos);
  WriteZip(z, {{"000000.txt", line}, {"000001.txt", ""}, {"000002.txt", line}, {"notes.md", "hi"}});
  EXPECT_NE(Messages(CheckSubmissionZip(z, ids)).find("notes.md: not the result file of an expected id"),
            std::string::npos);
  WriteZip(z, {{"000000.txt", line}, {"000001.txt", "Car -1 -1 0 0 1 2 3 1 1 1 1 1 nan 0 0.5\n"}, {"000002.txt", line}});
  EXPECT_NE(Messages(CheckSubmissionZip(z, ids)).find("000001.txt:1: field"), std::string::npos);
  // One location prefix, not the parser's again after it.
  EXPECT_EQ(Messages(CheckSubmissionZip(z, ids)).find("000001.txt:1: 000001.txt"), std::string::npos);
  WriteZip(z, {{"000000.txt", line}, {"000001.txt", "Car -1 -1 0 0 1 2 3 1 1 1 1 1 5 0\n"}, {"000002.txt", line}});
  EXPECT_NE(Messages(CheckSubmissionZip(z, ids)).find("000001.txt:1: 15 fields, expected 16"), std::string::npos);
  dir.Write("not.zip", "this is text");
  EXPECT_NE(Messages(CheckSubmissionZip(dir.path() + "/not.zip", ids)).find("not a readable zip"), std::string::npos);
}

TEST(Submission, StandardTestIdsAreTheKittiTestingSet) {
  const auto ids = StandardTestIds();
  ASSERT_EQ(ids.size(), 7518u);
  EXPECT_EQ(ids.front(), "000000");
  EXPECT_EQ(ids.back(), "007517");
}

}  // namespace
}  // namespace monolss
