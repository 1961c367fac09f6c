// End-to-end tests of the `monolss` binary: exit codes, messages and output files.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monolss/core/calibration.h"
#include "monolss/core/detection.h"
#include "monolss/core/kitti_label.h"
#include "tests/apps/cli_support.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;
using testing::RunMonolss;
using testing::RunResult;
using testing::ScratchDir;

const char* kGt =
    "Car 0.00 0 -1.58 587.01 150.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\n"
    "DontCare -1 -1 -10 737.69 163.56 790.86 197.98 -1 -1 -1 -1000 -1000 -1000 -10\n";
const char* kDet =
    "Car -1 -1 -1.58 587.0 150.3 614.1 200.1 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59 0.9\n";

// A tiny evaluation set: GT_DIR and DET_DIR with frames 000000..000049 (50 cars, so that the
// devkit's 41 recall points are all reached).
struct TinySet {
  ScratchDir dir;
  std::string gt, det;
  TinySet() {
    for (int i = 0; i < 50; ++i) {
      char id[8];
      std::snprintf(id, sizeof(id), "%06d", i);
      dir.Write(std::string("gt/") + id + ".txt", kGt);
      dir.Write(std::string("det/") + id + ".txt", kDet);
    }
    gt = dir.path() + "/gt";
    det = dir.path() + "/det";
  }
};

TEST(Cli, HelpForTheToolAndEveryCommand) {
  RunResult r = RunMonolss("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("eval"), std::string::npos);
  EXPECT_NE(r.output.find("demo"), std::string::npos);
  r = RunMonolss("eval --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--gt-dir", "--det-dir", "--split", "--kitti-root", "--classes",
                           "--overlaps", "--threads", "--json", "--stats-dir", "--plots",
                           "--lenient", "--missing-as-empty"}) {
    EXPECT_NE(r.output.find(flag), std::string::npos) << flag;
  }
  EXPECT_EQ(RunMonolss("demo --help").exit_code, 0);
  EXPECT_EQ(RunMonolss("").exit_code, 2);
  EXPECT_EQ(RunMonolss("nonsense").exit_code, 2);
}

TEST(Cli, EvalWritesTableJsonStatsAndPlots) {
  TinySet set;
  const std::string out = set.dir.path() + "/out";
  const RunResult r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det + " --classes Car" +
                          " --json " + out + "/r.json --stats-dir " + out + "/stats --plots " +
                          out + "/plots");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("100.0000  100.0000  100.0000"), std::string::npos)
      << r.output;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadFile(out + "/r.json"));
  EXPECT_EQ(j["schema"], "monolss.eval/1");
  EXPECT_EQ(j["num_frames"], 50);
  EXPECT_EQ(j["results"]["Car"]["3d"]["R40"][1], 100.0);
  EXPECT_EQ(j["results"]["Car"]["bev"]["precision"].size(), 3u);
  EXPECT_EQ(j["results"]["Car"]["bev"]["precision"][0].size(), 41u);
  EXPECT_EQ(j["results"]["Car"]["min_overlap"]["3d"], 0.7);
  for (const char* name : {"stats_car_detection.txt", "stats_car_orientation.txt",
                           "stats_car_detection_ground.txt", "stats_car_detection_3d.txt"}) {
    EXPECT_TRUE(fs::exists(out + "/stats/" + name)) << name;
  }
  for (const char* name : {"Car_2d.png", "Car_aos.png", "Car_bev.png", "Car_3d.png"}) {
    EXPECT_GT(fs::file_size(out + "/plots/" + name), 1000u) << name;
  }
}

TEST(Cli, AJsonFileIsReplacedOnlyWhenItIsAnEarlierOneOrWithOverwrite) {
  TinySet set;
  const std::string eval = "eval --quiet --gt-dir " + set.gt + " --det-dir " + set.det + " --classes Car --json ";
  const std::string json = set.dir.path() + "/r.json";
  ASSERT_EQ(RunMonolss(eval + json).exit_code, 0);
  const RunResult again = RunMonolss(eval + json);  // an earlier eval --json: replaced
  EXPECT_EQ(again.exit_code, 0) << again.output;
  const std::string notes = set.dir.Write("notes.json", "{\"mine\": true}\n");
  const RunResult refused = RunMonolss(eval + notes);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("the file there is not an earlier output of this kind"), std::string::npos) << refused.output;
  EXPECT_EQ(testing::ReadFile(notes), "{\"mine\": true}\n");
  const RunResult forced = RunMonolss(eval + notes + " --overwrite");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(testing::ReadFile(notes).find("monolss.eval/1"), std::string::npos);
}

TEST(Cli, EvalSplitOverlapsAndClasses) {
  TinySet set;
  const std::string split = set.dir.Write("two.txt", "000000\n000002");
  RunResult r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det + " --split " + split +
                    " --classes car,Pedestrian --overlaps loose --json " + set.dir.path() +
                    "/j.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json j = nlohmann::json::parse(testing::ReadFile(set.dir.path() + "/j.json"));
  EXPECT_EQ(j["num_frames"], 2);
  EXPECT_EQ(j["results"]["Car"]["min_overlap"]["bev"], 0.5);
  EXPECT_TRUE(j["results"]["Pedestrian"]["2d"].is_null());
  r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det +
          " --classes Car --overlaps Car:0.5,0.3,0.3 --json " + set.dir.path() + "/j.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = nlohmann::json::parse(testing::ReadFile(set.dir.path() + "/j.json"));
  EXPECT_EQ(j["results"]["Car"]["min_overlap"]["3d"], 0.3);
  EXPECT_EQ(RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det + " --classes Tram").exit_code, 2);
  EXPECT_EQ(RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det + " --overlaps 0.7,x,1").exit_code, 2);
}

TEST(Cli, MalformedInputNamesFileLineAndFieldAndWritesNothing) {
  TinySet set;
  set.dir.Write("det/000001.txt", std::string(kDet) + "Car -1 -1 0 1 2 x 4 1 1 1 1 1 1 1 0.5\n");
  const std::string json = set.dir.path() + "/r.json";
  RunResult r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det + " --json " + json);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("det/000001.txt:2: field 7 (x2): 'x' is not a number"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(json));

  r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det + " --lenient --json " + json);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("skipped 1 malformed line"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(json));

  set.dir.Write("det/000001.txt", "Car -1 -1 0 1 2 3 4 1 1 1 1 1 nan 1 0.5\n");
  r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("field 14 (z): 'nan' is not a finite number"), std::string::npos);

  set.dir.Write("det/000001.txt", kDet);
  set.dir.Write("gt/000002.txt", "Car 0 0 0 1 2 3\n");
  r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("gt/000002.txt:1: expected 15 fields"), std::string::npos) << r.output;
}

TEST(Cli, MissingResultFilesAreNamedUnlessTreatedAsEmpty) {
  TinySet set;
  fs::remove(set.det + "/000001.txt");
  RunResult r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("1 result file(s) missing, ids: 000001"), std::string::npos) << r.output;
  r = RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.det + " --missing-as-empty --classes Car");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("missing result file(s) read as empty"), std::string::npos);
  EXPECT_EQ(RunMonolss("eval --gt-dir " + set.gt + " --det-dir " + set.dir.path() + "/nope").exit_code, 2);
  EXPECT_EQ(RunMonolss("eval --det-dir " + set.det).exit_code, 2);  // neither --gt-dir nor --kitti-root
}

TEST(Cli, EvalOnRealKittiWithARootAndANamedSplit) {
  MONOLSS_REQUIRE_SHARED();
  const std::string kitti = testing::SharedDir() + "/kitti";
  const RunResult r = RunMonolss("eval --kitti-root " + kitti + " --split val_dev --det-dir " + kitti +
                          "/predictions/monodle_val_dev/data --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("19.1093   14.8489   13.3772"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("1885 frames"), std::string::npos);
}

// A rerun replaces the command's earlier set as a whole (no stale frame of the earlier run
// survives), and a directory of someone else's files is only written into with --overwrite,
// which keeps those files.
TEST(Cli, RefineRerunsReplaceTheirWholeSetAndKeepForeignFilesOnlyWithOverwrite) {
  ScratchDir dir;
  const std::string root = dir.path() + "/root", pred = dir.path() + "/pred", out = dir.path() + "/out";
  ASSERT_EQ(RunMonolss("synth scenes --out " + root + " --frames 8 --size 400x160 --seed 3").exit_code, 0);
  ASSERT_EQ(RunMonolss("synth predictions --kitti-root " + root + " --split val --out " + pred).exit_code, 0);
  const std::string refine = "refine --quiet --kitti-root " + root + " --det-dir " + pred + " --split ";
  ASSERT_EQ(RunMonolss(refine + "val --out " + out).exit_code, 0);
  ASSERT_TRUE(fs::exists(out + "/000003.txt") && fs::exists(out + "/000007.txt"));
  const RunResult r = RunMonolss(refine + dir.Write("one.txt", "000007\n") + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out + "/000003.txt")) << "a stale file of the earlier run survived";
  EXPECT_FALSE(fs::exists(out + "/000003.json"));
  EXPECT_TRUE(fs::exists(out + "/000007.txt"));
  EXPECT_EQ(testing::ReadFile(out + "/.monolss-set"), "monolss refine\n000007.json\n000007.txt\n");
  const std::string mine = dir.Write("theirs/notes.txt", "keep me\n");
  EXPECT_EQ(RunMonolss(refine + "val --out " + dir.path() + "/theirs").exit_code, 2);
  ASSERT_EQ(RunMonolss(refine + "val --out " + dir.path() + "/theirs --overwrite").exit_code, 0);
  EXPECT_EQ(testing::ReadFile(mine), "keep me\n");
  EXPECT_TRUE(fs::exists(dir.path() + "/theirs/000003.txt"));
}

TEST(Cli, DemoGeneratesPredictsAndEvaluates) {
  ScratchDir dir;
  const RunResult r = RunMonolss("demo --out " + dir.path() + " --frames 40");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("refined"), std::string::npos);
  EXPECT_NE(r.output.find("val split: 10 frames"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir.path() + "/eval/before.json"));
  EXPECT_TRUE(fs::exists(dir.path() + "/eval/refined.json"));
  EXPECT_TRUE(fs::exists(dir.path() + "/refinement.jpg"));
  EXPECT_TRUE(fs::exists(dir.path() + "/refined/000003.json"));
  EXPECT_TRUE(fs::exists(dir.path() + "/preview.png"));
  EXPECT_TRUE(fs::exists(dir.path() + "/kitti/training/image_2/000039.png"));
  EXPECT_TRUE(fs::exists(dir.path() + "/predictions/000003.json"));
  // The outputs are a valid KITTI root and result directory for `monolss eval`.
  const RunResult again = RunMonolss("eval --kitti-root " + dir.path() + "/kitti --split val --det-dir " +
                                     dir.path() + "/predictions");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  // Same seed, same bytes.
  ScratchDir second;
  ASSERT_EQ(RunMonolss("demo --out " + second.path() + " --frames 40").exit_code, 0);
  EXPECT_EQ(testing::ReadFile(dir.path() + "/predictions/000007.txt"),
            testing::ReadFile(second.path() + "/predictions/000007.txt"));
}

// The AP R40 row `metric` of `table`'s first class block as {before E, M, H, after E, M, H}.
std::vector<double> SideBySideRow(const std::string& table, const std::string& metric) {
  const size_t at = table.find("\n" + metric + " ");
  EXPECT_NE(at, std::string::npos) << table;
  std::vector<double> values;
  std::istringstream line(table.substr(at + metric.size() + 2, 200));
  double v;
  while (values.size() < 6 && line >> v) values.push_back(v);
  return values;
}

TEST(Cli, RefineEvalOnRealMonoDLEPredictionsRaisesCar3DAndNeverLowersBevOr3D) {
  MONOLSS_REQUIRE_SHARED();
  const std::string kitti = testing::SharedDir() + "/kitti";
  ScratchDir dir;
  const RunResult r = RunMonolss("refine-eval --kitti-root " + kitti + " --split val_dev --det-dir " +
                                 kitti + "/predictions/monodle_val_dev/data --classes Car --threads 2 --json " +
                                 dir.path() + "/r.json --out " + dir.path() + "/refined");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* metric : {"bev", "3d"}) {
    const std::vector<double> row = SideBySideRow(r.output, metric);
    ASSERT_EQ(row.size(), 6u) << r.output;
    for (int d = 0; d < 3; ++d) EXPECT_GE(row[3 + d], row[d]) << metric << " difficulty " << d;
  }
  const std::vector<double> ap3d = SideBySideRow(r.output, "3d");
  EXPECT_NEAR(ap3d[1], 14.85, 0.005);  // the official number for these predictions
  EXPECT_GE(ap3d[4] - ap3d[1], 1.0) << r.output;
  EXPECT_NE(r.output.find("20-40 m"), std::string::npos);
  // The table is what `monolss eval` gives on the written refined files.
  const RunResult eval = RunMonolss("eval --kitti-root " + kitti + " --split val_dev --det-dir " + dir.path() +
                                    "/refined --classes Car --threads 2");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const size_t row = eval.output.find("\n3D ");
  ASSERT_NE(row, std::string::npos) << eval.output;
  std::istringstream values(eval.output.substr(row + 4, 100));
  double easy = 0, moderate = 0, hard = 0;
  values >> easy >> moderate >> hard;
  EXPECT_NEAR(easy, ap3d[3], 0.0051) << eval.output;
  EXPECT_NEAR(moderate, ap3d[4], 0.0051) << eval.output;
  EXPECT_NEAR(hard, ap3d[5], 0.0051) << eval.output;
  const nlohmann::json doc = nlohmann::json::parse(testing::ReadFile(dir.path() + "/r.json"));
  EXPECT_EQ(doc["schema"], "monolss.refine_eval/1");
  EXPECT_NEAR(doc["before"]["results"]["Car"]["3d"]["R40"][1].get<double>(), 14.8489, 1e-4);
  EXPECT_EQ(doc["depth_mae"]["Car"].size(), 3u);
}

TEST(Cli, RefineWritesEveryFrameKeepingBoxesAndScores) {
  MONOLSS_REQUIRE_SHARED();
  const std::string kitti = testing::SharedDir() + "/kitti";
  const std::string det = kitti + "/predictions/monodle_val_dev/data";
  ScratchDir dir;
  std::string ids;
  const std::vector<std::string> some = {"000001", "000004", "000006", "000015", "000020"};
  for (const std::string& id : some) ids += id + "\n";
  const std::string split = dir.Write("ids.txt", ids);
  const RunResult r = RunMonolss("refine --kitti-root " + kitti + " --split " + split +
                                 " --det-dir " + det + " --out " + dir.path() + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("refined"), std::string::npos);
  for (const std::string& id : some) {
    const auto before = ReadLabelFile(det + "/" + id + ".txt", {LabelFormat::kResult});
    const auto after = ReadDetections(dir.path() + "/out/" + id + ".txt");
    ASSERT_EQ(before.size(), after.size()) << id;
    for (size_t i = 0; i < before.size(); ++i) {
      EXPECT_EQ(after[i].object.box.x1, before[i].box.x1);
      EXPECT_EQ(after[i].object.box.y2, before[i].box.y2);
      EXPECT_EQ(after[i].object.score, before[i].score);
      EXPECT_GT(after[i].object.box3d.z, 0);
      EXPECT_LE(std::abs(after[i].object.box3d.z - before[i].box3d.z), 0.15 * before[i].box3d.z + 0.01);
    }
  }
  // The same run with --sequence also writes every frame.
  ASSERT_EQ(RunMonolss("refine --kitti-root " + kitti + " --split " + split + " --det-dir " + det +
                       " --sequence --out " + dir.path() + "/seq").exit_code, 0);
  EXPECT_TRUE(fs::exists(dir.path() + "/seq/000015.txt"));
}

TEST(Cli, RefineBadInputIsNamed) {
  MONOLSS_REQUIRE_SHARED();
  const std::string kitti = testing::SharedDir() + "/kitti";
  const std::string det = kitti + "/predictions/monodle_val_dev/data";
  ScratchDir dir;
  const std::string split = dir.Write("ids.txt", "000001\n");
  const std::string common = " --kitti-root " + kitti + " --split " + split + " --out " + dir.path() + "/o";
  RunResult r = RunMonolss("refine --det-dir " + det + common + " --sigma ground=abc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("'abc' is not a number"), std::string::npos) << r.output;
  r = RunMonolss("refine --det-dir " + det + common + " --disable gravity");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown refinement term 'gravity'"), std::string::npos) << r.output;
  // A missing result file, and a broken sidecar, name the file.
  dir.Write("det/placeholder.txt", "");
  r = RunMonolss("refine --det-dir " + dir.path() + "/det" + common);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("000001.txt: missing result file"), std::string::npos) << r.output;
  dir.Write("det/000001.txt", testing::ReadFile(det + "/000001.txt"));
  dir.Write("det/000001.json", "{\"schema\": \"monolss.detections/1\", \"objects\": [");
  r = RunMonolss("refine --det-dir " + dir.path() + "/det" + common);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("000001.json: not valid JSON"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() + "/o/000001.txt"));
  // A frame without image and without a size.
  const std::string root = dir.path() + "/root";
  dir.Write("root/training/calib/000001.txt", testing::ReadFile(kitti + "/training/calib/000001.txt"));
  fs::remove(dir.path() + "/det/000001.json");
  r = RunMonolss("refine --det-dir " + dir.path() + "/det --kitti-root " + root + " --split " + split +
                 " --out " + dir.path() + "/o");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("frame 000001: no image"), std::string::npos) << r.output;
}

TEST(Cli, SynthScenesPredictionsAndFit) {
  ScratchDir dir;
  RunResult r = RunMonolss("synth scenes --out " + dir.path() + "/k --frames 8 --seed 4 --size 640x200 --classes Car,Pedestrian --preview " + dir.path() + "/p.png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote 8 frames"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir.path() + "/p.png"));
  const std::string label = testing::ReadFile(dir.path() + "/k/training/label_2/000001.txt");
  EXPECT_EQ(label.find("Cyclist"), std::string::npos);
  r = RunMonolss("synth predictions --kitti-root " + dir.path() + "/k --split trainval --out " + dir.path() + "/d --seed 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.path() + "/d/000007.json"));
  r = RunMonolss("synth fit-errors --kitti-root " + dir.path() + "/k --split trainval --det-dir " + dir.path() + "/d --plot " + dir.path() + "/fit.png");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("sigma(z) ="), std::string::npos);
  EXPECT_TRUE(fs::exists(dir.path() + "/fit.png"));
  EXPECT_EQ(RunMonolss("synth scenes --out " + dir.path() + "/x --size 640by200").exit_code, 2);
  EXPECT_EQ(RunMonolss("synth scenes --out " + dir.path() + "/x --classes Tram").exit_code, 2);
  EXPECT_EQ(RunMonolss("synth predictions --kitti-root " + dir.path() + "/nope --split val --out " + dir.path() + "/y").exit_code, 2);
  EXPECT_EQ(RunMonolss("synth --help").exit_code, 0);
}

TEST(Cli, DetectOnTheSixRealImages) {
  MONOLSS_REQUIRE_SHARED();
  ScratchDir dir;
  const std::string kitti = testing::SharedDir() + "/kitti";
  const std::string weights = testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth";
  const std::string split = dir.Write("six.txt", "000000\n000001\n000002\n000003\n000004\n000005\n");
  RunResult r = RunMonolss("detect --weights " + weights + " --kitti-root " + kitti + " --split " + split +
                           " --out " + dir.path() + "/det --threshold 0.06 --viz " + dir.path() + "/viz --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int lines = 0;
  for (const char* id : {"000000", "000001", "000002", "000003", "000004", "000005"}) {
    const std::string txt = dir.path() + "/det/" + id + ".txt";
    ASSERT_TRUE(fs::exists(txt)) << id;  // every image gets a file
    EXPECT_GT(fs::file_size(dir.path() + "/viz/" + id + ".png"), 10000u);
    const Calibration calib = ReadCalibrationFile(kitti + "/training/calib/" + id + ".txt");
    const std::vector<Detection> dets = ReadDetections(txt);  // .txt and its sidecar agree
    for (const Detection& d : dets) {
      ++lines;
      const KittiObject& o = d.object;
      ASSERT_TRUE(d.samples.has_value());
      // ry and alpha are tied by the ray through the 2D box centre; the 3D box is in front.
      const double u = (o.box.x1 + o.box.x2) / 2;
      const double ray = std::atan2(u - calib.P2()(0, 2), calib.P2()(0, 0));
      EXPECT_NEAR(std::remainder(o.box3d.ry - o.alpha - ray, 2 * M_PI), 0, 0.011) << id;
      EXPECT_GT(o.box3d.z, 0);
      EXPECT_GT(o.box3d.h, 0);
      // Geometry with 2 decimals, score with 4.
      const std::string line = FormatLabelLine(o);
      EXPECT_NE(testing::ReadFile(txt).find(line), std::string::npos) << line;
    }
  }
  EXPECT_GT(lines, 20);
  // The results evaluate.
  r = RunMonolss("eval --kitti-root " + kitti + " --split " + split + " --det-dir " + dir.path() + "/det");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Clear errors: no image, a calib without P2, weights of another model.
  dir.Write("bad_calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  r = RunMonolss("detect --weights " + weights + " --image " + kitti + "/training/image_2/000001.png --calib " +
                 dir.path() + "/bad_calib.txt --out " + dir.path() + "/x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no P2"), std::string::npos) << r.output;
  r = RunMonolss("detect --weights " + weights + " --image " + dir.path() + "/six.txt --calib " + kitti +
                 "/training/calib/000001.txt --out " + dir.path() + "/x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot read the image"), std::string::npos) << r.output;
  r = RunMonolss("detect --weights " + testing::SharedDir() + "/fixtures/monolss_reference/pickle_features_zip.pth --image " +
                 kitti + "/training/image_2/000001.png --calib " + kitti + "/training/calib/000001.txt --out " + dir.path() + "/x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("does not match the MonoLSS network"), std::string::npos) << r.output;
}

// --winograd-isa avx2 gives an AVX2 machine's detections on any CPU with AVX2: the same boxes to
// the files' rounding as the widest path; on an AVX-512 CPU the sidecars' full-precision depths
// show that another path ran.
TEST(Cli, DetectOnANarrowerKernelPath) {
  MONOLSS_REQUIRE_SHARED();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    GTEST_SKIP() << "the CPU has no AVX2+FMA";
  }
  ScratchDir dir;
  const std::string kitti = testing::SharedDir() + "/kitti";
  const std::string weights = testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth";
  const std::string split = dir.Write("three.txt", "000000\n000003\n000005\n");
  const std::string detect = "detect --weights " + weights + " --kitti-root " + kitti + " --split " + split +
                             " --threshold 0.06 --threads 2 --out " + dir.path();
  RunResult r = RunMonolss(detect + "/widest");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunMonolss(detect + "/avx2 --winograd-isa avx2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int compared = 0;
  bool sidecars_differ = false;
  for (const char* id : {"000000", "000003", "000005"}) {
    const std::string widest = dir.path() + "/widest/" + id, avx2 = dir.path() + "/avx2/" + id;
    const std::vector<Detection> a = ReadDetections(widest + ".txt"), b = ReadDetections(avx2 + ".txt");
    ASSERT_EQ(a.size(), b.size()) << id;
    for (size_t i = 0; i < a.size(); ++i, ++compared) {
      const KittiObject &x = a[i].object, &y = b[i].object;
      EXPECT_EQ(x.type, y.type) << id;
      for (const auto& [p, q] : {std::pair{x.alpha, y.alpha}, {x.box.x1, y.box.x1}, {x.box.y1, y.box.y1},
                                 {x.box.x2, y.box.x2}, {x.box.y2, y.box.y2}, {x.box3d.h, y.box3d.h},
                                 {x.box3d.w, y.box3d.w}, {x.box3d.l, y.box3d.l}, {x.box3d.x, y.box3d.x},
                                 {x.box3d.y, y.box3d.y}, {x.box3d.z, y.box3d.z}, {x.box3d.ry, y.box3d.ry}}) {
        EXPECT_NEAR(p, q, 0.011) << id << " detection " << i;  // 2 decimals: one rounding step apart at most
      }
      EXPECT_NEAR(*x.score, *y.score, 1.1e-4) << id << " detection " << i;
    }
    sidecars_differ |= testing::ReadFile(widest + ".json") != testing::ReadFile(avx2 + ".json");
  }
  EXPECT_GT(compared, 5);
  if (__builtin_cpu_supports("avx512f")) {
    EXPECT_TRUE(sidecars_differ) << "--winograd-isa avx2 ran the widest path";
  }
  r = RunMonolss(detect + "/x --winograd-isa avx1024");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--winograd-isa"), std::string::npos) << r.output;
}

// An output that is, or lies inside, an input of the same run is refused before anything runs,
// and the inputs are left byte for byte as they were.
TEST(Cli, OutputsNeverOverwriteInputs) {
  MONOLSS_REQUIRE_SHARED();
  ScratchDir dir;
  const std::string kitti = testing::SharedDir() + "/kitti";
  const std::string weights = testing::SharedDir() + "/fixtures/monolss_reference/checkpoint_zip.pth";
  const std::string det = dir.path() + "/det";
  fs::copy(kitti + "/predictions/monodle_val_dev/data", det);
  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(det)) before[e.path().string()] = testing::ReadFile(e.path().string());
  const std::string root = "--kitti-root " + kitti + " --split val_dev";
  const struct {
    std::string command, message;
  } cases[] = {
      {"refine " + root + " --det-dir " + det + " --out " + det, "--out " + det + " is the input --det-dir"},
      {"refine-eval " + root + " --det-dir " + det + " --out " + det + "/refined", "lies inside the input --det-dir"},
      {"eval " + root + " --det-dir " + det + " --json " + det + "/000001.txt", "lies inside the input --det-dir"},
      {"eval " + root + " --det-dir " + det + " --stats-dir " + kitti + "/training/label_2", "is the input the ground truth"},
      {"detect --weights " + weights + " " + root + " --out " + kitti + "/training/calib", "the calibrations of --kitti-root"},
      {"detect --weights " + weights + " --image " + kitti + "/training/image_2/000001.png --calib " + kitti +
           "/training/calib/000001.txt --out " + dir.path() + " --viz " + weights, "is the input --weights"},
      {"synth predictions " + root + " --out " + kitti + "/training/label_2", "the labels of --kitti-root"},
      {"synth fit-errors " + root + " --det-dir " + det + " --plot " + det + "/fit.png", "lies inside the input --det-dir"},
      {"submit merge --parts " + det + " --split " + kitti + "/ImageSets/val_dev.txt --out " + det + "/s.zip", "lies inside the input --parts"},
  };
  for (const auto& c : cases) {
    const RunResult r = RunMonolss(c.command);
    EXPECT_EQ(r.exit_code, 2) << c.command << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.command << "\n" << r.output;
  }
  std::map<std::string, std::string> after;
  for (const auto& e : fs::directory_iterator(det)) after[e.path().string()] = testing::ReadFile(e.path().string());
  EXPECT_TRUE(before == after) << "an input changed";
}

// The monolss program never loads LibTorch (training is the separate monolss-train).
TEST(Cli, TheMainProgramLinksNoLibTorch) {
  ScratchDir dir;
  ASSERT_EQ(std::system(("ldd " MONOLSS_BINARY " > " + dir.path() + "/ldd.txt").c_str()), 0);
  const std::string libraries = testing::ReadFile(dir.path() + "/ldd.txt");
  EXPECT_NE(libraries.find("libdnnl"), std::string::npos) << libraries;  // the engine is there
  EXPECT_EQ(libraries.find("libtorch"), std::string::npos) << libraries;
  EXPECT_EQ(libraries.find("libc10"), std::string::npos) << libraries;
}

// `monolss train` runs monolss-train from beside the executable, and says so when it is not there.
TEST(Cli, TrainWithoutTheTrainingProgramIsAClearError) {
  ScratchDir dir;
  const std::string copy = dir.path() + "/monolss";
  fs::copy_file(MONOLSS_BINARY, copy);
  fs::permissions(copy, fs::perms::owner_all);
  const RunResult r = RunCommand(copy + " train --help");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(dir.path() + "/monolss-train is missing"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("MONOLSS_WITH_TORCH"), std::string::npos) << r.output;
  const RunResult help = RunCommand(copy + " --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("train"), std::string::npos) << help.output;
}

}  // namespace
}  // namespace monolss
