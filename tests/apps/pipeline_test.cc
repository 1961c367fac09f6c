// The pipelines on their own (apps/pipeline): the defaults and checks both doors rely on, and
// runs on the real KITTI files of ../shared against the libraries they put together.
#include <filesystem>
#include <functional>

#include <gtest/gtest.h>

#include "monolss/apps/pipeline/detection.h"
#include "monolss/apps/pipeline/evaluation.h"
#include "monolss/apps/pipeline/refinement.h"
#include "monolss/apps/pipeline/submission.h"
#include "monolss/core/error.h"
#include "monolss/core/eval/eval_input.h"
#include "monolss/core/kitti_root.h"
#include "tests/core/test_support.h"

namespace monolss::pipeline {
namespace {

namespace fs = std::filesystem;

using testing::ErrorMessageOf;

std::string Kitti() { return testing::SharedDir() + "/kitti"; }

#define SKIP_WITHOUT_SHARED()                                                  \
  if (!fs::is_directory(Kitti())) GTEST_SKIP() << "SKIPPED: no shared KITTI data"

TEST(RefineSettings, DefaultsAreDecidedHere) {
  RefineSettings s;
  EXPECT_EQ(s.RefinerOptions().max_iterations, 100);
  s.sequence = true;
  EXPECT_EQ(s.RefinerOptions().max_iterations, 1000);  // sequence problems are larger
  EXPECT_EQ(s.WindowFor(false), 30);                    // one's own video: 3 s at 10 Hz
  EXPECT_EQ(s.WindowFor(true), 0);                      // a KITTI root: whole recordings
  s.window = 12;
  EXPECT_EQ(s.WindowFor(true), 12);
  EXPECT_EQ(s.WindowFor(false), 12);
}

TEST(RefineSettings, RefusesWhatTheCommandRefuses) {
  const auto problem = [](const std::function<void(RefineSettings&)>& change) {
    RefineSettings s;
    change(s);
    return ErrorMessageOf([&] { s.RefinerOptions(); });
  };
  EXPECT_NE(problem([](RefineSettings& s) { s.sigmas = {{"ground", 0.3}, {"ground", 0.5}}; })
                .find("the term 'ground' is given twice"),
            std::string::npos);
  EXPECT_NE(problem([](RefineSettings& s) { s.loss = "l1"; }).find("--loss: expected huber, cauchy or none"), std::string::npos);
  EXPECT_NE(problem([](RefineSettings& s) { s.threads = -5; }).find("--threads: expected 0 (one per core) or more, got -5"),
            std::string::npos);
  EXPECT_NE(problem([](RefineSettings& s) { s.window = 10; }).find("--window goes with --sequence"), std::string::npos);
  EXPECT_NE(problem([](RefineSettings& s) { s.enable = {"gravity"}; }).find("gravity"), std::string::npos);
  EXPECT_NE(problem([](RefineSettings& s) { s.max_iterations = -1; }).find("--max-iterations"), std::string::npos);
}

TEST(RefinementOptions, SourcesMustGoTogether) {
  RefinementOptions o;
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("--det-dir is required"), std::string::npos);
  o.files.det_dir = "det";
  o.files.kitti_root = "kitti";
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("--kitti-root needs --split"), std::string::npos);
  o.files.kitti_root.clear();
  o.files.split = "val";
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("--split goes with --kitti-root"), std::string::npos);
}

TEST(Refinement, RunsASplitAndWritesOneSet) {
  SKIP_WITHOUT_SHARED();
  testing::ScratchDir dir;
  RefinementOptions o;
  o.files.kitti_root = Kitti();
  o.files.split = dir.Write("split.txt", "000001\n000004\n000006\n");
  o.files.det_dir = Kitti() + "/predictions/monodle_val_dev/data";
  o.out_dir = dir.path() + "/out";
  const Refinement r = RunRefinement(o);
  ASSERT_EQ(r.inputs.size(), 3u);
  EXPECT_EQ(r.inputs[1].id, "000004");
  EXPECT_EQ(r.inputs[1].width, 1242);  // from training/image_sizes.txt: the image is absent
  for (const char* id : {"000001", "000004", "000006"}) {
    EXPECT_TRUE(fs::exists(o.out_dir + "/" + id + ".txt")) << id;
    EXPECT_TRUE(fs::exists(o.out_dir + "/" + id + ".json")) << id;
  }
  EXPECT_NE(r.run.BriefReport().find("3 images, "), std::string::npos) << r.run.BriefReport();
  EXPECT_NE(r.run.BriefReport().find(" refined, kept as given: "), std::string::npos) << r.run.BriefReport();
  // The output never meets an input.
  o.out_dir = o.files.det_dir;
  EXPECT_NE(ErrorMessageOf([&] { RunRefinement(o); }).find("--out"), std::string::npos);
}

TEST(ClassOverlaps, EveryClassAndOverlapIsChecked) {
  ClassOverlaps c;
  EXPECT_EQ(c.EvalClasses().size(), 3u);
  EXPECT_DOUBLE_EQ(c.EvalClasses()[0].min_overlap[2], 0.7);
  c.set = "loose";
  EXPECT_DOUBLE_EQ(c.EvalClasses()[0].min_overlap[2], 0.5);
  c.all = std::array<double, 3>{0.6, 0.6, 0.6};
  EXPECT_DOUBLE_EQ(c.EvalClasses()[1].min_overlap[0], 0.6);
  c.per_class = {{"car", {0.7, 0.7, 0.7}}};  // names match case-insensitively
  EXPECT_DOUBLE_EQ(c.EvalClasses()[0].min_overlap[1], 0.7);
  c.per_class.push_back({"Car", {0.5, 0.5, 0.5}});
  EXPECT_NE(ErrorMessageOf([&] { c.EvalClasses(); }).find("class 'Car' is given twice"), std::string::npos);
  c.per_class = {{"Van", {0.5, 0.5, 0.5}}};
  EXPECT_NE(ErrorMessageOf([&] { c.EvalClasses(); }).find("class 'Van' is not among --classes"), std::string::npos);
  c = ClassOverlaps();
  c.classes = {"Car", "Bus"};
  EXPECT_NE(ErrorMessageOf([&] { c.EvalClasses(); }).find("--classes: unknown evaluation class 'Bus'"), std::string::npos);
  c.classes = {"Car", "car"};
  EXPECT_NE(ErrorMessageOf([&] { c.EvalClasses(); }).find("'car' is given twice"), std::string::npos);
  c = ClassOverlaps();
  c.set = "strict";
  EXPECT_NE(ErrorMessageOf([&] { c.EvalClasses(); }).find("'strict'"), std::string::npos);
}

TEST(Evaluation, GivesTheEvaluatorsResultAndWritesItsOutputs) {
  SKIP_WITHOUT_SHARED();
  testing::ScratchDir dir;
  EvaluationOptions o;
  o.kitti_root = Kitti();
  o.split = "val_dev";
  o.det_dir = Kitti() + "/predictions/monodle_val_dev/data";
  o.json_path = dir.path() + "/r.json";
  o.stats_dir = dir.path() + "/stats";
  const Evaluation e = RunEvaluation(o);
  const KittiRoot root(Kitti());
  const eval::EvalResult direct =
      eval::Evaluate(eval::LoadEvalFrames(root.LabelDir(), o.det_dir, root.ReadSplit("val_dev")), eval::EvalOptions());
  EXPECT_EQ(e.result.num_frames, direct.num_frames);
  EXPECT_EQ(e.result.classes[0].curves[3].ap_r40, direct.classes[0].curves[3].ap_r40);
  EXPECT_TRUE(fs::exists(o.json_path));
  EXPECT_TRUE(fs::exists(o.stats_dir + "/stats_car_detection_3d.txt"));
  o.ids = std::vector<std::string>{"000001"};
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("as ids or as a split, not both"), std::string::npos);
  EvaluationOptions none;
  none.det_dir = "d";
  EXPECT_NE(ErrorMessageOf([&] { none.Validate(); }).find("exactly one of --gt-dir and --kitti-root"), std::string::npos);
}

TEST(DetectionOptions, SourcesCamerasAndRangesAreChecked) {
  DetectionOptions o;
  o.weights = "w.pth";
  o.out = "out";
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("give one of --image, --images, --video"), std::string::npos);
  o.image = "a.png";
  EXPECT_NO_THROW(o.Validate());
  o.split = "val";
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("--split and --part go with --kitti-root"), std::string::npos);
  o.split.clear();
  o.viz = "pictures.gif";
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("--viz pictures.gif: pictures go into a folder"), std::string::npos);
  o.viz = "pictures.mp4";
  EXPECT_NO_THROW(o.Validate());
  o.batch = 0;
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("--batch: expected 1..64, got 0"), std::string::npos);
  o.batch = 1;
  o.input_width = 9000;
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("--input-size: expected 32..8192"), std::string::npos);
  o.input_width = 1280;
  o.convolutions = "fft";
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("unknown algorithm 'fft'"), std::string::npos);
  o.convolutions = "auto";
  o.image.clear();
  o.kitti_root = "kitti";
  o.split = "val";
  o.calib = "c.txt";
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("--kitti-root brings each frame's calibration"), std::string::npos);
}

TEST(SubmissionOptions, ShardsWorkDirsAndArchivesGoTogether) {
  SubmissionOptions o;
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("needs --weights and --kitti-root"), std::string::npos);
  o.weights = "w.pth", o.kitti_root = "kitti";
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("give --out submission.zip"), std::string::npos);
  o.out = "s.zip";
  EXPECT_NO_THROW(o.Validate());
  EXPECT_EQ(o.WorkDir(), "s.zip.work");
  o.shard_index = 2, o.shard_count = 2;
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("shard 2/2: need 0 <= I < N"), std::string::npos);
  o.shard_index = 1;
  EXPECT_NE(ErrorMessageOf([&] { o.Validate(); }).find("a shard needs --work-dir"), std::string::npos);
}

}  // namespace
}  // namespace monolss::pipeline
