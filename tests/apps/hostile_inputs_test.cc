// Hostile inputs over every command, table-driven: each row damages or misuses something (in its
// own directory, on copies of a small synthetic world), runs the command, and checks the exit
// code, a fragment of the message, and that no file anywhere changed: every input byte-identical,
// no earlier output replaced, nothing half-written or left over. Rows that succeed name the one
// new path they may write.
// check-submission answers 1 for an archive the server would refuse, 2 when it cannot check.
#include <sys/stat.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "monolss/core/crc32.h"
#include "tests/apps/cli_support.h"
#include "tests/apps/hostile_world.h"

namespace monolss {
namespace {

using testing::HostileCase;

struct Hostile {
  const char* name;
  enum Needs { kNothing, kWeights, kTraining } needs;
  std::function<std::string(const HostileCase&)> command;  // prepares the case, returns the arguments
  int exit_code;
  const char* message;
  // With exit code 0: the one new path the run may create in its directory.
  const char* new_output = "";
};

// Frequently used argument lists.
std::string Refine(const std::string& root, const std::string& det, const std::string& out) {
  return "refine --kitti-root " + root + " --split val --det-dir " + det + " --out " + out;
}
std::string Eval(const std::string& root, const std::string& det) {
  return "eval --kitti-root " + root + " --split val --det-dir " + det;
}
std::string Detect(const HostileCase& c, const std::string& root) {
  return "detect --weights " + c.world().weights + " --kitti-root " + root + " --split val";
}
std::string Submit(const HostileCase& c, const std::string& root, const std::string& threshold = "0.05") {
  return "submit --weights " + c.world().weights + " --kitti-root " + root + " --threshold " + threshold + " --threads 2";
}
// detect on one of the world's 400x160 images with the camera options given.
std::string OwnImage(const HostileCase& c, const std::string& camera) {
  return "detect --weights w --image " + c.world().root + "/training/image_2/000003.png " + camera + " --out " + c.Path("o");
}
// DIR/imgs holding the world's image 000003.png under each of these names; returns the folder.
std::string ImagesFolder(const HostileCase& c, std::initializer_list<const char*> names) {
  std::filesystem::create_directories(c.Path("imgs"));
  for (const char* name : names) {
    std::filesystem::copy_file(c.world().root + "/training/image_2/000003.png", c.Path("imgs/") + name);
  }
  return c.Path("imgs");
}

// An OpenCV FileStorage camera file (the calibration sample's layout): line 2 is camera_matrix,
// line 6 its data, line 9 the first after it.
std::string CameraYaml(const std::string& data, const std::string& width = "400", const std::string& height = "160") {
  return "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: " + data +
         "\nimage_width: " + width + "\nimage_height: " + height + "\n";
}
const char* const kBadCameraP2 = "P2: 0 0 200 45 0 0 80 0.2 0 0 1 0.003\n";
const char* const kGoodLine = "Car -1 -1 0.5 10 20 110 80 1.5 1.6 3.9 2 1.7 33.5 0.4 0.7\n";

// A PNG of a valid signature and header chunk that declares width x height, with no pixel data.
std::string PngDeclaring(uint32_t width, uint32_t height) {
  const auto be32 = [](uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16 & 255), char(v >> 8 & 255), char(v & 255)};
  };
  const std::string ihdr = "IHDR" + be32(width) + be32(height) + std::string("\x08\x02\x00\x00\x00", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + ihdr + be32(Crc32(ihdr)) + be32(0) + "IDAT" +
         be32(Crc32("IDAT")) + be32(0) + "IEND" + be32(Crc32("IEND"));
}

const std::vector<Hostile>& Cases() {
  using H = Hostile;
  static const std::vector<Hostile> cases = {
      // ---- eval
      {"EvalMissingDetDir", H::kNothing, [](const HostileCase& c) { return Eval(c.world().root, c.Path("none")); }, 2, "none"},
      {"EvalDetDirIsAFile", H::kNothing, [](const HostileCase& c) { return Eval(c.world().root, c.Write("f", "x")); }, 2, "f"},
      {"EvalBadNumberInResult", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Write("pred/000003.txt", "Car -1 -1 0.5 10 20 110 80 1.5 1.6 x 2 1.7 33.5 0.4 0.7\n");
         return Eval(c.world().root, det);
       }, 2, "000003.txt:1: field"},
      {"EvalWrongFieldCount", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Write("pred/000003.txt", "Car -1 -1 0.5 10 20 110 80 1.5\n");
         return Eval(c.world().root, det);
       }, 2, "000003.txt:1:"},
      {"EvalUnderflowingNumber", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Write("pred/000003.txt", "Car -1 -1 0.5 10 20 110 80 1.5 1.6 3.9 2 1.7 33.5 1e-400 0.7\n");
         return Eval(c.world().root, det);
       }, 2, "underflows"},
      {"EvalNanInResult", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Write("pred/000007.txt", "Car -1 -1 nan 10 20 110 80 1.5 1.6 3.9 2 1.7 33.5 0.4 0.7\n");
         return Eval(c.world().root, det);
       }, 2, "000007.txt:1: field"},
      {"EvalMissingResultFile", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         std::filesystem::remove(det + "/000007.txt");
         return Eval(c.world().root, det);
       }, 2, "000007"},
      {"EvalUnknownSplit", H::kNothing, [](const HostileCase& c) {
         return "eval --kitti-root " + c.world().root + " --split nosuch --det-dir " + c.world().pred; }, 2, "nosuch"},
      {"EvalSplitWithDuplicateIds", H::kNothing, [](const HostileCase& c) {
         return "eval --kitti-root " + c.world().root + " --split " + c.Write("s.txt", "000003\n000003\n") +
                " --det-dir " + c.world().pred; }, 2, "appears twice"},
      {"EvalJsonIsADirectory", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_directories(c.Path("j"));
         return Eval(c.world().root, c.world().pred) + " --json " + c.Path("j"); }, 2, "is a directory"},
      {"EvalJsonInsideTheDetections", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         return Eval(c.world().root, det) + " --json " + det + "/r.json"; }, 2, "lies inside the input --det-dir"},
      {"EvalJsonOverAResultFile", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         return Eval(c.world().root, det) + " --json " + det + "/000003.txt"; }, 2, "lies inside the input --det-dir"},
      {"EvalStatsDirHoldsOtherFiles", H::kNothing, [](const HostileCase& c) {
         c.Write("stats/notes.txt", "mine\n");
         return Eval(c.world().root, c.world().pred) + " --stats-dir " + c.Path("stats"); }, 2, "did not write (e.g. notes.txt)"},
      {"EvalPlotsIsAFile", H::kNothing, [](const HostileCase& c) {
         return Eval(c.world().root, c.world().pred) + " --plots " + c.Write("p", "x"); }, 2, "is a file"},
      {"EvalUnknownClass", H::kNothing, [](const HostileCase& c) {
         return Eval(c.world().root, c.world().pred) + " --classes Bus"; }, 2, "--classes: unknown evaluation class 'Bus'"},
      {"EvalBadOverlaps", H::kNothing, [](const HostileCase& c) {
         return Eval(c.world().root, c.world().pred) + " --overlaps 0.7,x,0.7"; }, 2, "--overlaps"},
      {"EvalNegativeThreads", H::kNothing, [](const HostileCase& c) {
         return Eval(c.world().root, c.world().pred) + " --threads -1"; }, 2, "--threads: must be 0 or more, got -1"},
      {"EvalDamagedGroundTruth", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Write("root/training/label_2/000003.txt", "Car 0.0 x -1.5 10 20 110 80 1.5 1.6 3.9 2 1.7 33.5 0.4\n");
         return Eval(root, c.world().pred); }, 2, "label_2/000003.txt:1: field"},
      {"EvalFailingRunKeepsTheEarlierJson", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Succeed(Eval(c.world().root, det) + " --json " + c.Path("r.json"));
         c.Write("pred/000003.txt", "Car -1 -1 0.5 10 20 110 80 1.5\n");
         return Eval(c.world().root, det) + " --json " + c.Path("r.json"); }, 2, "000003.txt:1:"},
      {"EvalFailingRunKeepsTheEarlierPlots", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Succeed(Eval(c.world().root, det) + " --plots " + c.Path("plots"));
         c.Write("pred/000003.txt", "Car -1 -1 0.5 10 20 110 80 1.5\n");
         return Eval(c.world().root, det) + " --plots " + c.Path("plots"); }, 2, "000003.txt:1:"},
      {"EvalByteOrderMarkLosesNoLine", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Write("pred/000003.txt", "\xEF\xBB\xBF" + testing::ReadFile(det + "/000003.txt"));
         return Eval(c.world().root, det) + " --json " + c.Path("out.json"); }, 0, "", "out.json"},

      // ---- refine
      {"RefineOutIsTheDetDir", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         return Refine(c.world().root, det, det); }, 2, "is the input --det-dir"},
      {"RefineOutInsideTheLabels", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return Refine(root, c.world().pred, root + "/training/label_2"); }, 2, "the labels of --kitti-root"},
      {"RefineOutIsTheKittiRoot", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return Refine(root, c.world().pred, root); }, 2, "contains the input"},
      {"RefineOutHoldsOtherFiles", H::kNothing, [](const HostileCase& c) {
         c.Write("out/keep.txt", "mine\n");
         return Refine(c.world().root, c.world().pred, c.Path("out")); }, 2, "did not write (e.g. keep.txt)"},
      {"RefineOutIsAFile", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Write("out", "x")); }, 2, "is a file"},
      {"RefineOutUnderAFile", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Write("f", "x") + "/out"); }, 2, "is a file, not a directory"},
      {"RefineZeroFocalLength", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Write("root/training/calib/000003.txt", kBadCameraP2);
         return Refine(root, c.world().pred, c.Path("out")); }, 2, "calib/000003.txt:1: P2: focal lengths fx = 0"},
      {"RefineHugeFocalLength", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Write("root/training/calib/000003.txt", "P2: 1e308 0 200 45 0 1e308 80 0.2 0 0 1 0.003\n");
         return Refine(root, c.world().pred, c.Path("out")); }, 2, "implausible"},
      {"RefineSingularCamera", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Write("root/training/calib/000003.txt", "P2: 700 0 200 45 0 700 80 0.2 0 0 0 0\n");
         return Refine(root, c.world().pred, c.Path("out")); }, 2, "KITTI's form"},
      {"RefineNonFiniteCalibration", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Write("root/training/calib/000003.txt", "P2: 700 0 200 inf 0 700 80 0.2 0 0 1 0\n");
         return Refine(root, c.world().pred, c.Path("out")); }, 2, "not a finite number"},
      {"RefineCalibrationWithoutP2", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Write("root/training/calib/000007.txt", "P0: 700 0 200 0 0 700 80 0 0 0 1 0\n");
         return Refine(root, c.world().pred, c.Path("out")); }, 2, "000007.txt: no P2"},
      {"RefineMissingCalibration", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         std::filesystem::remove(root + "/training/calib/000007.txt");
         return Refine(root, c.world().pred, c.Path("out")); }, 2, "calib/000007.txt"},
      {"RefineSidecarOfAnotherFrame", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         std::filesystem::remove(det + "/000003.json");
         std::filesystem::copy_file(det + "/000007.json", det + "/000003.json");
         return Refine(c.world().root, det, c.Path("out")); }, 2, "000003.json: frame is \"000007\""},
      {"RefineSidecarNotJson", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Write("pred/000003.json", "{\"schema\": ");
         return Refine(c.world().root, det, c.Path("out")); }, 2, "000003.json: not valid JSON (parse error"},
      {"RefineSidecarCountDiffers", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Write("pred/000003.txt", testing::ReadFile(det + "/000003.txt") + kGoodLine);
         return Refine(c.world().root, det, c.Path("out")); }, 2, "objects, but"},
      {"RefineSidecarWrongType", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Edit(det + "/000003.json", "\"depth_sigma\"", "\"depth_sigma\": \"x\", \"was\"");
         return Refine(c.world().root, det, c.Path("out")); }, 2, "object 1: depth_sigma must be a number"},
      {"RefineSidecarDirMissingOne", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         std::filesystem::create_directories(c.Path("side"));
         std::filesystem::copy_file(det + "/000003.json", c.Path("side/000003.json"));
         return Refine(c.world().root, det, c.Path("out")) + " --sidecar-dir " + c.Path("side"); },
       2, "side/000007.json: missing sidecar for frame 000007"},
      {"RefineMissingResultFile", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         std::filesystem::remove(det + "/000007.txt");
         return Refine(c.world().root, det, c.Path("out")); }, 2, "missing result file for frame 000007"},
      {"RefineImageSizesDisagree", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         std::filesystem::remove_all(root + "/training/image_2");
         const std::string sizes = c.Write("sizes.txt", "000003 400 160\n000007 400 160\n000003 1242 375\n");
         return Refine(root, c.world().pred, c.Path("out")) + " --image-sizes " + sizes; },
       2, "sizes.txt:3: field id: '000003' appears twice with different sizes"},
      {"RefineImageSizeZero", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         std::filesystem::remove_all(root + "/training/image_2");
         const std::string sizes = c.Write("sizes.txt", "000003 0 160\n000007 400 160\n");
         return Refine(root, c.world().pred, c.Path("out")) + " --image-sizes " + sizes; }, 2, "sizes.txt:1:"},
      {"RefineBadSigma", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Path("out")) + " --sigma box2d=abc"; }, 2, "--sigma: 'abc' is not a number"},
      {"RefineUnknownTerm", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Path("out")) + " --enable gravity"; }, 2, "gravity"},
      {"RefineUnknownLoss", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Path("out")) + " --loss l7"; }, 2, "--loss"},
      {"RefineNegativeIterations", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Path("out")) + " --max-iterations -1"; }, 2, "--max-iterations: must be 1 or more"},
      {"RefineZeroDepthSigmaScale", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Path("out")) + " --depth-sigma-scale 0"; }, 2, "--depth-sigma-scale: must be more than 0"},
      {"RefineNegativeThreads", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Path("out")) + " --threads -2"; }, 2, "--threads: must be 0 or more"},
      {"RefineFailingRunKeepsTheEarlierSet", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Succeed(Refine(root, c.world().pred, c.Path("out")));
         c.Write("root/training/calib/000007.txt", kBadCameraP2);
         return Refine(root, c.world().pred, c.Path("out")); }, 2, "must be positive"},
      {"RefineMissingSidecarsAreNamed", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         std::filesystem::remove(det + "/000007.json");
         return Refine(c.world().root, det, c.Path("out")); }, 0, "1 of 2 frames have no sidecar (000007)", "out"},

      // ---- refine-eval
      {"RefineEvalOutIsTheDetDir", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         return "refine-eval --kitti-root " + c.world().root + " --split val --det-dir " + det + " --out " + det; },
       2, "is the input --det-dir"},
      {"RefineEvalJsonIsADirectory", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_directories(c.Path("j"));
         return "refine-eval --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred + " --json " + c.Path("j"); },
       2, "is a directory"},
      {"RefineEvalPlotsInsideOut", H::kNothing, [](const HostileCase& c) {
         return "refine-eval --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred + " --out " +
                c.Path("o") + " --plots " + c.Path("o/plots"); }, 2, "overlap"},
      {"RefineEvalDamagedGroundTruth", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Write("root/training/label_2/000007.txt", "Car 0.0 0 -1.5 10 20 110\n");
         return "refine-eval --kitti-root " + root + " --split val --det-dir " + c.world().pred + " --out " + c.Path("o"); },
       2, "label_2/000007.txt:1:"},
      {"RefineEvalUnknownClass", H::kNothing, [](const HostileCase& c) {
         return "refine-eval --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred + " --classes Bus"; },
       2, "--classes"},

      // ---- detect
      {"DetectOutIsTheCalibrations", H::kWeights, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return Detect(c, root) + " --out " + root + "/training/calib"; }, 2, "the calibrations of --kitti-root"},
      {"DetectOutIsTheLabels", H::kWeights, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return Detect(c, root) + " --out " + root + "/training/label_2"; }, 2, "the labels of --kitti-root"},
      {"DetectOutIsTheWeights", H::kWeights, [](const HostileCase& c) {
         return "detect --weights " + c.world().weights + " --kitti-root " + c.world().root + " --split val --out " +
                c.world().weights; }, 2, "is the input --weights"},
      {"DetectOutHoldsOtherFiles", H::kWeights, [](const HostileCase& c) {
         c.Write("out/000003.txt", "my results\n");
         return Detect(c, c.world().root) + " --out " + c.Path("out"); }, 2, "did not write (e.g. 000003.txt)"},
      {"DetectVizIsOut", H::kWeights, [](const HostileCase& c) {
         return Detect(c, c.world().root) + " --out " + c.Path("o") + " --viz " + c.Path("o"); }, 2, "overlap"},
      {"DetectTruncatedWeights", H::kWeights, [](const HostileCase& c) {
         const std::string bytes = testing::ReadFile(c.world().weights);
         const std::string w = c.Write("w.pth", bytes.substr(0, bytes.size() / 2));
         return "detect --weights " + w + " --kitti-root " + c.world().root + " --split val --out " + c.Path("o"); },
       2, "w.pth"},
      {"DetectFlippedBytesInWeights", H::kWeights, [](const HostileCase& c) {
         std::string bytes = testing::ReadFile(c.world().weights);
         for (size_t i = bytes.size() / 2; i < bytes.size() / 2 + 64; ++i) bytes[i] = static_cast<char>(~bytes[i]);
         const std::string w = c.Write("w.pth", bytes);
         return "detect --weights " + w + " --kitti-root " + c.world().root + " --split val --out " + c.Path("o"); },
       2, "CRC"},
      {"DetectWeightsAreText", H::kWeights, [](const HostileCase& c) {
         const std::string w = c.Write("w.pth", "not a checkpoint\n");
         return "detect --weights " + w + " --kitti-root " + c.world().root + " --split val --out " + c.Path("o"); },
       2, "w.pth"},
      {"DetectMissingWeights", H::kNothing, [](const HostileCase& c) {
         return "detect --weights " + c.Path("none.pth") + " --kitti-root " + c.world().root + " --split val --out " + c.Path("o"); },
       2, "none.pth"},
      {"DetectTruncatedImage", H::kWeights, [](const HostileCase& c) {
         const std::string bytes = testing::ReadFile(c.world().root + "/training/image_2/000003.png");
         const std::string image = c.Write("cut.png", bytes.substr(0, bytes.size() / 2));
         return "detect --weights " + c.world().weights + " --image " + image + " --calib " + c.world().root +
                "/training/calib/000003.txt --out " + c.Path("o"); }, 2, "cut.png: cannot read the image: corrupt or truncated PNG"},
      {"DetectImageIsText", H::kWeights, [](const HostileCase& c) {
         return "detect --weights " + c.world().weights + " --image " + c.Write("a.png", "hello\n") + " --calib " +
                c.world().root + "/training/calib/000003.txt --out " + c.Path("o"); }, 2, "not a PNG or JPEG"},
      {"DetectZeroFocalLength", H::kWeights, [](const HostileCase& c) {
         return "detect --weights " + c.world().weights + " --image " + c.world().root + "/training/image_2/000003.png --calib " +
                c.Write("calib.txt", kBadCameraP2) + " --out " + c.Path("o"); }, 2, "calib.txt:1: P2: focal lengths"},
      {"DetectSplitFrameWithoutImage", H::kWeights, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         std::filesystem::remove(root + "/training/image_2/000007.png");
         return Detect(c, root) + " --out " + c.Path("o"); }, 2, "000007.png"},
      {"DetectFailingRunKeepsTheEarlierSet", H::kWeights, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Succeed(Detect(c, root) + " --out " + c.Path("o") + " --viz " + c.Path("v"));
         c.Write("root/training/calib/000007.txt", kBadCameraP2);
         return Detect(c, root) + " --out " + c.Path("o") + " --viz " + c.Path("v"); }, 2, "must be positive"},
      {"DetectZeroBatch", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --kitti-root " + c.world().root + " --split val --out " + c.Path("o") + " --batch 0"; },
       2, "--batch: must be 1 or more"},
      {"DetectThresholdAboveOne", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --kitti-root " + c.world().root + " --split val --out " + c.Path("o") + " --threshold 2"; },
       2, "--threshold: must be 0 or more and at most 1, got 2"},
      {"DetectZeroInputSize", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --kitti-root " + c.world().root + " --split val --out " + c.Path("o") + " --input-size 0 0"; },
       2, "--input-size"},
      {"DetectImageWithoutCalib", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --image " + c.world().root + "/training/image_2/000003.png --out " + c.Path("o"); },
       2, "no camera: give one of --calib"},
      // ---- detect: one's own cameras, folders and videos
      {"DetectIntrinsicsThreeNumbers", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,700,200"); }, 2, "--intrinsics '700,700,200': expected fx,fy,cx,cy"},
      {"DetectIntrinsicsNotANumber", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,abc,200,80"); }, 2, "--intrinsics: fy 'abc' is not a finite number"},
      {"DetectIntrinsicsNan", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics nan,700,200,80"); }, 2, "fx 'nan' is not a finite number"},
      {"DetectIntrinsicsNegativeFocal", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics -700,700,200,80"); }, 2, "fx = -700, fy = 700 must be positive"},
      {"DetectIntrinsicsPrincipalPointFarOutside", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,700,5000,80"); }, 2, "(5000, 80) lies far outside the 400x160 image"},
      {"DetectIntrinsicsSquashedPixels", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,100,200,80"); }, 2, "differ by more than 4x"},
      {"DetectTwoCameras", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,700,200,80 --calib " + c.world().root + "/training/calib/000003.txt"); },
       2, "more than one camera"},
      {"DetectCameraWithKittiRoot", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --kitti-root " + c.world().root + " --split val --intrinsics 700,700,200,80 --out " +
                c.Path("o"); }, 2, "--kitti-root brings each frame's calibration"},
      {"DetectTwoSources", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,700,200,80 --video " + c.Write("v.avi", "x")); }, 2, "give one of --image"},
      {"DetectYamlForAnotherResolution", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("cam.yaml", CameraYaml("[700, 0, 200, 0, 700, 80, 0, 0, 1]", "1920", "1080"))); },
       2, "calibrated for 1920x1080 images, but the image is 400x160"},
      {"DetectYamlFisheye", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("cam.yaml", CameraYaml("[700, 0, 200, 0, 700, 80, 0, 0, 1]") +
                                                              "distortion_model: equidistant\n")); },
       2, "cam.yaml:9: field distortion_model: 'equidistant' is not supported"},
      {"DetectYamlDistortionBlacksOutTheImage", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("cam.yaml", CameraYaml("[700, 0, 200, 0, 700, 80, 0, 0, 1]") +
                                                              "distortion_coefficients: [1e10, 0, 0, 0]\n")); },
       2, "000003.png: the camera: the lens distortion leaves only"},
      {"DetectDistortionOptionBlacksOutTheVideo", H::kNothing, [](const HostileCase& c) {
         c.Succeed("synth scenes --frames 2 --size 400x160 --out " + c.Path("s") + " --video " + c.Path("v.avi"));
         return "detect --weights w --video " + c.Path("v.avi") + " --camera " +
                c.Write("cam.yaml", CameraYaml("[400, 0, 200, 0, 400, 80, 0, 0, 1]") + "distortion_coefficients: [0, 0, 5, 5]\n") +
                " --out " + c.Path("o"); }, 2, "v.avi: the camera: the lens distortion leaves only"},
      {"DetectYamlMatrixTooShort", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("cam.yaml", CameraYaml("[700, 0, 200, 0, 700, 80]"))); },
       2, "cam.yaml:2: camera_matrix: rows x cols = 3 x 3 but data holds 6 values"},
      {"DetectYamlValueNotANumber", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("cam.yaml", CameraYaml("[700, 0, x, 0, 700, 80, 0, 0, 1]"))); },
       2, "cam.yaml:6: field camera_matrix value 3: 'x'"},
      {"DetectYamlNotYaml", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("cam.yaml", "camera_matrix: [1, 2\n  - x: ]\n")); },
       2, "cam.yaml:"},
      {"DetectYamlWithoutMatrix", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("cam.yaml", "image_width: 400\nimage_height: 160\n")); },
       2, "cam.yaml: no camera_matrix"},
      {"DetectYamlSixDistortionCoefficients", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("cam.yaml", CameraYaml("[700, 0, 200, 0, 700, 80, 0, 0, 1]") +
                                                              "distortion_coefficients: [0.1, 0, 0, 0, 0, 0]\n")); },
       2, "6 values (OpenCV's model takes 4, 5, 8, 12 or 14)"},
      {"DetectImagesFolderWithADamagedPng", H::kNothing, [](const HostileCase& c) {
         c.Write("imgs/b.png", "not an image\n");
         return "detect --weights w --images " + ImagesFolder(c, {"a.png"}) + " --intrinsics 700,700,200,80 --out " + c.Path("o"); },
       2, "imgs/b.png"},
      {"DetectImagesFolderWithoutImages", H::kNothing, [](const HostileCase& c) {
         c.Write("imgs/notes.txt", "x\n");
         return "detect --weights w --images " + c.Path("imgs") + " --intrinsics 700,700,200,80 --out " + c.Path("o"); },
       2, "imgs: no PNG or JPEG images in this folder"},
      {"DetectImagesTwoWithOneId", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --images " + ImagesFolder(c, {"a.png", "a.PNG"}) + " --intrinsics 700,700,200,80 --out " + c.Path("o"); },
       2, "a second image with the id 'a'"},
      {"DetectImagesListNamesANonImage", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --images " + c.Write("list.txt", "# frames\n\nscan.bmp\n") +
                " --intrinsics 700,700,200,80 --out " + c.Path("o"); }, 2, "list.txt:3: 'scan.bmp' is not a .png"},
      {"DetectImagesListNamesAMissingFile", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --images " + c.Write("list.txt", "gone.png\n") +
                " --intrinsics 700,700,200,80 --out " + c.Path("o"); }, 2, "gone.png: missing image"},
      {"DetectOutIsTheImagesFolder", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return "detect --weights w --images " + root + "/training/image_2 --intrinsics 700,700,200,80 --out " + root +
                "/training/image_2"; }, 2, "is the input --images"},
      {"DetectVizVideoInsideTheImages", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return "detect --weights w --images " + root + "/training/image_2 --intrinsics 700,700,200,80 --out " + c.Path("o") +
                " --viz " + root + "/training/image_2/v.avi"; }, 2, "lies inside the input --images"},
      {"DetectOutAmongTheListedImages", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return "detect --weights w --images " + c.Write("list.txt", root + "/training/image_2/000003.png\n") +
                " --intrinsics 700,700,200,80 --out " + root + "/training/image_2/det"; },
       2, "lies inside the input the images listed in --images"},
      {"DetectVideoIsText", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --video " + c.Write("v.avi", "not a video\n") + " --intrinsics 700,700,200,80 --out " +
                c.Path("o"); }, 2, "v.avi: cannot be read as a video"},
      {"DetectVideoMissing", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --video " + c.Path("none.mp4") + " --intrinsics 700,700,200,80 --out " + c.Path("o"); },
       2, "none.mp4: no such video file"},
      {"DetectEveryZero", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,700,200,80 --every 0"); }, 2, "--every: must be 1 or more, got 0"},
      {"DetectUnknownVirtualCameraMode", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,700,200,80 --virtual-camera maybe"); }, 2, "--virtual-camera: expected auto, on or off"},
      {"DetectVirtualFocalZero", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 700,700,200,80 --virtual-focal 0"); }, 2, "--virtual-focal"},
      {"DetectImagesSkipsOtherFiles", H::kWeights, [](const HostileCase& c) {
         const std::string images = ImagesFolder(c, {"f1.png"});
         c.Write("imgs/notes.txt", "x\n");
         return "detect --weights " + c.world().weights + " --images " + images +
                " --intrinsics 700,700,200,80 --out " + c.Path("o"); }, 0, "skipping 1 file(s)", "o"},
      {"DetectUnknownPart", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --kitti-root " + c.world().root + " --split val --part validation --out " + c.Path("o"); },
       2, "--part must be training or testing"},
      {"DetectOutIsAFile", H::kWeights, [](const HostileCase& c) {
         return Detect(c, c.world().root) + " --out " + c.Write("o", "x"); }, 2, "is a file"},

      // ---- submit, merge, check-submission
      {"SubmitOutIsTheWeights", H::kWeights, [](const HostileCase& c) {
         return Submit(c, c.world().root) + " --out " + c.world().weights; }, 2, "is the input --weights"},
      {"SubmitOutIsADirectory", H::kWeights, [](const HostileCase& c) {
         std::filesystem::create_directories(c.Path("z"));
         return Submit(c, c.world().root) + " --out " + c.Path("z"); }, 2, "is a directory"},
      {"SubmitOutUnderAFile", H::kWeights, [](const HostileCase& c) {
         return Submit(c, c.world().root) + " --out " + c.Write("f", "x") + "/s.zip"; }, 2, "is a file, not a directory"},
      {"SubmitWorkDirHoldsResultsWithoutResume", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --out " + c.Path("s.zip"));
         return Submit(c, c.world().root) + " --out " + c.Path("s.zip"); }, 2, "pass --resume"},
      {"SubmitResumeWithAnotherThreshold", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --out " + c.Path("s.zip"));
         return Submit(c, c.world().root, "0.3") + " --out " + c.Path("s.zip") + " --resume"; },
       2, "threshold was 0.05, now 0.3"},
      {"SubmitResumeWithRefine", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --out " + c.Path("s.zip"));
         return Submit(c, c.world().root) + " --out " + c.Path("s.zip") + " --resume --refine"; }, 2, "refine was no, now yes"},
      {"SubmitResumeWithOtherWeights", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --out " + c.Path("s.zip"));
         const std::string w = c.Write("other.pth", testing::ReadFile(c.world().weights) + "\n");
         return "submit --weights " + w + " --kitti-root " + c.world().root + " --threshold 0.05 --out " + c.Path("s.zip") +
                " --resume"; }, 2, "weights was crc32"},
      {"SubmitResumeOverADamagedResult", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --out " + c.Path("s.zip"));
         c.Write("s.zip.work/000003.txt", "Car -1 -1 0.5 10 20 110\n");
         return Submit(c, c.world().root) + " --out " + c.Path("s.zip") + " --resume"; }, 2, "a damaged result of the earlier run"},
      {"SubmitBadShard", H::kWeights, [](const HostileCase& c) {
         return Submit(c, c.world().root) + " --work-dir " + c.Path("w") + " --shard 3/2"; }, 2, "need 0 <= I < N"},
      {"SubmitShardNotIOverN", H::kWeights, [](const HostileCase& c) {
         return Submit(c, c.world().root) + " --work-dir " + c.Path("w") + " --shard half"; }, 2, "--shard: expected I/N"},
      {"SubmitZeroFocalLength", H::kWeights, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Write("root/testing/calib/000007.txt", kBadCameraP2);
         return Submit(c, root) + " --out " + c.Path("s.zip"); }, 2, "must be positive"},
      {"SubmitMissingImage", H::kWeights, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         std::filesystem::remove(root + "/testing/image_2/000007.png");
         return Submit(c, root) + " --out " + c.Path("s.zip"); }, 2, "missing image"},
      {"SubmitFailingRunKeepsTheEarlierArchive", H::kWeights, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         c.Succeed(Submit(c, root) + " --out " + c.Path("s.zip") + " --work-dir " + c.Path("w1"));
         c.Write("root/testing/calib/000007.txt", kBadCameraP2);
         return Submit(c, root) + " --out " + c.Path("s.zip") + " --work-dir " + c.Path("w2"); }, 2, "must be positive"},
      {"MergeBadLineKeepsTheEarlierArchive", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --work-dir " + c.Path("a") + " --shard 0/2");
         c.Succeed(Submit(c, c.world().root) + " --work-dir " + c.Path("b") + " --shard 1/2");
         const std::string merge = "submit merge --kitti-root " + c.world().root + " --parts " + c.Path("a") + " " +
                                   c.Path("b") + " --out " + c.Path("m.zip");
         c.Succeed(merge);
         c.Write("b/000007.txt", "Car -1 -1 0.5 10 20 110\n");
         return merge; }, 2, "not written, the archive would be invalid"},
      {"MergeMissingIds", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --work-dir " + c.Path("a") + " --shard 0/2");
         return "submit merge --kitti-root " + c.world().root + " --parts " + c.Path("a") + " --out " + c.Path("m.zip"); },
       2, "do not cover every id"},
      {"MergePartsOfDifferentRuns", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --work-dir " + c.Path("a") + " --shard 0/2");
         c.Succeed(Submit(c, c.world().root, "0.3") + " --work-dir " + c.Path("b") + " --shard 1/2");
         return "submit merge --kitti-root " + c.world().root + " --parts " + c.Path("a") + " " + c.Path("b") +
                " --out " + c.Path("m.zip"); }, 2, "other settings"},
      {"MergeTheSameShardTwice", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --work-dir " + c.Path("a") + " --shard 0/2");
         std::filesystem::copy(c.Path("a"), c.Path("b"));
         return "submit merge --kitti-root " + c.world().root + " --parts " + c.Path("a") + " " + c.Path("b") +
                " --out " + c.Path("m.zip"); }, 2, "given twice"},
      {"MergeOutInsideAPart", H::kNothing, [](const HostileCase& c) {
         c.Write("a/000003.txt", "");
         return "submit merge --kitti-root " + c.world().root + " --parts " + c.Path("a") + " --out " + c.Path("a/m.zip"); },
       2, "lies inside the input --parts"},
      {"MergeARecordedPartWithAForeignOne", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --work-dir " + c.Path("a") + " --shard 0/2");
         c.Write("b/000007.txt", "");
         return "submit merge --kitti-root " + c.world().root + " --parts " + c.Path("a") + " " + c.Path("b") +
                " --out " + c.Path("m.zip"); }, 2, "b/.monolss-submit: missing, while other parts have theirs"},
      {"MergeForeignResultsIsAllowed", H::kNothing, [](const HostileCase& c) {
         c.Write("a/000003.txt", "");
         c.Write("a/000007.txt", "");
         return "submit merge --kitti-root " + c.world().root + " --parts " + c.Path("a") + " --out " + c.Path("m.zip"); },
       0, "their settings cannot be", "m.zip"},
      {"CheckSubmissionMemberFailsItsCrc", H::kWeights, [](const HostileCase& c) {
         c.Succeed(Submit(c, c.world().root) + " --out " + c.Path("s.zip"));
         std::string bytes = testing::ReadFile(c.Path("s.zip"));
         bytes[40] = static_cast<char>(bytes[40] ^ 0x55);  // inside the first member's data
         std::filesystem::remove(c.Path("s.zip"));
         c.Write("bad.zip", bytes);
         return "check-submission " + c.Path("bad.zip") + " --split " + c.world().root + "/ImageSets/test.txt"; },
       1, "bad.zip"},
      {"CheckSubmissionNotAZip", H::kNothing, [](const HostileCase& c) {
         return "check-submission " + c.Write("s.zip", "PK not really\n"); }, 1, "s.zip: not a readable zip archive"},
      {"CheckSubmissionMissingArchive", H::kNothing, [](const HostileCase& c) {
         return "check-submission " + c.Path("none.zip"); }, 2, "none.zip"},

      // ---- synth
      {"SynthScenesOntoAKittiRoot", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --out " + c.CopyRoot(); }, 2, "did not write"},
      {"SynthScenesSizeZero", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --size 0x0 --out " + c.Path("r"); }, 2, "--size '0x0'"},
      {"SynthScenesSizeTiny", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --size 10x10 --out " + c.Path("r"); }, 2, "64..8192"},
      {"SynthScenesSizeNotWxH", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --size 640 --out " + c.Path("r"); }, 2, "expected WIDTHxHEIGHT"},
      {"SynthScenesZeroFrames", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 0 --out " + c.Path("r"); }, 2, "--frames: must be 1 or more"},
      {"SynthScenesNegativeFrames", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames -1 --out " + c.Path("r"); }, 2, "--frames"},
      {"SynthScenesUnknownClass", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --classes Car,Bus --out " + c.Path("r"); }, 2, "cannot place class 'Bus'"},
      {"SynthScenesIdsBeyondSixDigits", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 5 --first-id 999998 --out " + c.Path("r"); }, 2, "--first-id"},
      {"SynthScenesOutIsAFile", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --out " + c.Write("r", "x"); }, 2, "is a file"},
      {"SynthScenesPreviewIsADirectory", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_directories(c.Path("p"));
         return "synth scenes --frames 2 --out " + c.Path("r") + " --preview " + c.Path("p"); }, 2, "is a directory"},
      {"SynthPredictionsOverTheLabels", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return "synth predictions --kitti-root " + root + " --split val --out " + root + "/training/label_2"; },
       2, "the labels of --kitti-root"},
      {"SynthPredictionsOutHoldsOtherFiles", H::kNothing, [](const HostileCase& c) {
         c.Write("o/readme.md", "mine\n");
         return "synth predictions --kitti-root " + c.world().root + " --split val --out " + c.Path("o"); },
       2, "did not write (e.g. readme.md)"},
      {"SynthPredictionsNegativeFalsePositives", H::kNothing, [](const HostileCase& c) {
         return "synth predictions --kitti-root " + c.world().root + " --split val --out " + c.Path("o") +
                " --false-positives -1"; }, 2, "--false-positives"},
      {"SynthPredictionsUnknownSplit", H::kNothing, [](const HostileCase& c) {
         return "synth predictions --kitti-root " + c.world().root + " --split nosuch --out " + c.Path("o"); }, 2, "nosuch"},
      {"FitErrorsUnknownClass", H::kNothing, [](const HostileCase& c) {
         return "synth fit-errors --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred + " --class Bus"; },
       2, "--class 'Bus': not a KITTI class"},
      {"FitErrorsClassWithoutGroundTruth", H::kNothing, [](const HostileCase& c) {
         return "synth fit-errors --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred + " --class Tram"; },
       2, "no ground-truth objects"},
      {"FitErrorsPlotIsADirectory", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_directories(c.Path("p"));
         return "synth fit-errors --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred +
                " --plot " + c.Path("p"); }, 2, "is a directory"},
      {"FitErrorsMissingDetDir", H::kNothing, [](const HostileCase& c) {
         return "synth fit-errors --kitti-root " + c.world().root + " --split val --det-dir " + c.Path("none"); }, 2, "none"},

      // ---- files that are not what they claim: read bounded, refused by kind, keys given twice
      {"CameraIsDevZero", H::kNothing, [](const HostileCase& c) { return OwnImage(c, "--camera /dev/zero"); }, 2,
       "/dev/zero: not a regular file (a FIFO, device or socket)"},
      {"CameraIsAFifo", H::kNothing, [](const HostileCase& c) {
         ::mkfifo(c.Path("fifo").c_str(), 0600);  // reading it would block until a writer comes
         return OwnImage(c, "--camera " + c.Path("fifo")); }, 2, "fifo: not a regular file"},
      {"CameraYamlTooLarge", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("big.yaml", CameraYaml("[400, 0, 200, 0, 400, 80, 0, 0, 1]") +
                                                                  std::string(2 << 20, '#'))); }, 2, "larger than 1024 kB"},
      {"CameraYamlKeyTwice", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--camera " + c.Write("c.yaml", CameraYaml("[400, 0, 200, 0, 400, 80, 0, 0, 1]") +
                                                               "image_width: 640\n")); }, 2, "'image_width' is given twice"},
      {"CalibIsADirectory", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_directories(c.Path("calib"));
         return OwnImage(c, "--calib " + c.Path("calib")); }, 2, "a directory, not a file"},
      {"EvalSplitIsDevZero", H::kNothing, [](const HostileCase& c) {
         return "eval --kitti-root " + c.world().root + " --split /dev/zero --det-dir " + c.world().pred; }, 2,
       "split '/dev/zero': not a regular file"},
      {"RefineOutIsEmpty", H::kNothing, [](const HostileCase& c) {
         return "refine --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred + " --out ''"; }, 2,
       "must not be empty"},
      {"EvalJsonIsEmpty", H::kNothing, [](const HostileCase& c) { return Eval(c.world().root, c.world().pred) + " --json ''"; },
       2, "must not be empty"},
      {"DetectImageNamedLikeTheCameraFile", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --images " + ImagesFolder(c, {"camera.png"}) + " --intrinsics 400,400,200,80 --out " + c.Path("o"); },
       2, "camera.png: its results (camera.txt) would replace the camera.txt"},
      {"EvalJsonIsTheUsersFile", H::kNothing, [](const HostileCase& c) {
         return Eval(c.world().root, c.world().pred) + " --json " + c.Write("notes.json", "{\"mine\": 1}\n"); }, 2,
       "notes.json: the file there is not an earlier output of this kind"},
      {"SubmitMergeOutIsNotAZip", H::kNothing, [](const HostileCase& c) {
         return "submit merge --parts " + c.world().pred + " --split " + c.Write("s.txt", "000003\n000007\n") + " --out " +
                c.Write("s.zip", "my notes\n"); }, 2, "s.zip: the file there is not an earlier output of this kind"},
      {"DetectImageDeclaresTenGigapixels", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --image " + c.Write("big.png", PngDeclaring(100000, 100000)) +
                " --intrinsics 400,400,200,80 --out " + c.Path("o"); }, 2, "more than the 100000000 pixels allowed"},
      {"DetectCalibWithASkew", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--calib " + c.Write("skew.txt", "P2: 400 50 200 0 0 400 80 0 0 0 1 0\n")); }, 2,
       "skew.txt: P2 has a skew of 50 px, which the detector cannot honour"},
      {"DetectVizIsAGif", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 400,400,200,80 --viz " + c.Path("v.gif")); }, 2, "v.gif: pictures go into a folder"},
      {"DetectOverwriteOntoAFolderNamedLikeAResult", H::kNothing, [](const HostileCase& c) {
         c.Write("o/a.txt/mine", "a folder of the user's, named like a result file\n");
         return "detect --weights w --images " + ImagesFolder(c, {"a.png"}) + " --intrinsics 400,400,200,80 --overwrite --out " +
                c.Path("o"); }, 2, "cannot write a.txt there: "},
      {"DetectOutIsADanglingSymlink", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_symlink(c.Path("gone"), c.Path("o"));
         return OwnImage(c, "--intrinsics 400,400,200,80"); }, 2, "gone, which does not exist"},
      {"DetectImageNameWithANewline", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --images " + ImagesFolder(c, {"a\nb.png"}) + " --intrinsics 400,400,200,80 --out " + c.Path("o"); },
       2, "a\\x0ab.png': the image's name holds a control character"},
      {"DetectVizOntoTheUsersVideo", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 400,400,200,80 --viz " + c.Write("talk.mp4", "my notes, named .mp4\n")); }, 2,
       "talk.mp4: the file there is not an earlier output of this kind"},
      {"EvalJsonIsADanglingSymlink", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_symlink(c.Path("gone.json"), c.Path("r.json"));
         return Eval(c.world().root, c.world().pred) + " --json " + c.Path("r.json"); }, 2, "which does not exist"},
      {"RefineOutIsADanglingSymlink", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_symlink(c.Path("gone"), c.Path("r"));
         return Refine(c.world().root, c.world().pred, c.Path("r")); }, 2, "which does not exist"},
      {"SubmitOutIsADanglingSymlink", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_symlink(c.Path("gone.zip"), c.Path("s.zip"));
         return "submit merge --parts " + c.world().pred + " --split " + c.Write("s.txt", "000003\n000007\n") + " --out " +
                c.Path("s.zip"); }, 2, "which does not exist"},
      {"SynthScenesPreviewIsTheUsersFile", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --out " + c.Path("d") + " --preview " + c.Write("p.png", "mine\n"); }, 2,
       "p.png: the file there is not an earlier output of this kind"},
      {"SynthScenesVideoIsTheUsersFile", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --out " + c.Path("d") + " --video " + c.Write("v.mkv", "mine\n"); }, 2,
       "v.mkv: the file there is not an earlier output of this kind"},
      {"SynthScenesOutWithAControlCharacter", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --out '" + c.Path("d\x01") + "'"; }, 2, "'d\\x01' holds a control character"},
      {"FitErrorsPlotIsTheUsersFile", H::kNothing, [](const HostileCase& c) {
         return "synth fit-errors --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred + " --plot " +
                c.Write("fit.png", "mine\n"); }, 2, "fit.png: the file there is not an earlier output of this kind"},
      // ---- special files, limits and duplicates in every reader
      {"DetectWeightsIsAFifo", H::kNothing, [](const HostileCase& c) {
         ::mkfifo(c.Path("w.pth").c_str(), 0600);
         return "detect --weights " + c.Path("w.pth") + " --image " + c.world().root + "/training/image_2/000003.png " +
                "--intrinsics 400,400,200,80 --out " + c.Path("o"); }, 2, "not a regular file (a FIFO, device or socket)"},
      {"DetectWeightsIsADirectory", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_directories(c.Path("w.pth"));
         return "detect --weights " + c.Path("w.pth") + " --image " + c.world().root + "/training/image_2/000003.png " +
                "--intrinsics 400,400,200,80 --out " + c.Path("o"); }, 2, "a directory, not a file"},
      {"DetectWeightsLinkToDevZero", H::kNothing, [](const HostileCase& c) {
         std::filesystem::create_symlink("/dev/zero", c.Path("w.pth"));
         return "detect --weights " + c.Path("w.pth") + " --image " + c.world().root + "/training/image_2/000003.png " +
                "--intrinsics 400,400,200,80 --out " + c.Path("o"); }, 2, "not a regular file (a FIFO, device or socket)"},
      {"DetectCalibIsDevZero", H::kNothing, [](const HostileCase& c) { return OwnImage(c, "--calib /dev/zero"); }, 2,
       "/dev/zero: not a regular file"},
      {"DetectImagesListIsDevZero", H::kNothing, [](const HostileCase& c) {
         return "detect --weights w --images /dev/zero --intrinsics 400,400,200,80 --out " + c.Path("o"); }, 2,
       "/dev/zero: not a regular file"},
      {"DetectMaxImagePixelsZero", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 400,400,200,80 --max-image-pixels 0"); }, 2, "--max-image-pixels: must be 1 or more, got 0"},
      {"DetectImageOverAGivenPixelBudget", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 400,400,200,80 --max-image-pixels 1000"); }, 2,
       "000003.png: the image is 400 x 160 = 64000 pixels, more than the 1000 pixels allowed"},
      {"DetectInputSizeNotAMultipleOf32", H::kNothing, [](const HostileCase& c) {
         return OwnImage(c, "--intrinsics 400,400,200,80 --input-size 1000 384"); }, 2, "multiples of 32"},
      {"EvalResultLinkToDevZero", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         std::filesystem::remove(det + "/000003.txt");
         std::filesystem::create_symlink("/dev/zero", det + "/000003.txt");
         return Eval(c.world().root, det); }, 2, "000003.txt: not a regular file"},
      {"EvalResultFileTooLarge", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Write("pred/000003.txt", std::string(size_t{65} << 20, ' '));
         return Eval(c.world().root, det); }, 2, "000003.txt: larger than 65536 kB"},
      {"EvalSplitIsAFifo", H::kNothing, [](const HostileCase& c) {
         ::mkfifo(c.Path("split.txt").c_str(), 0600);
         return "eval --kitti-root " + c.world().root + " --split " + c.Path("split.txt") + " --det-dir " + c.world().pred; },
       2, "not a regular file"},
      {"EvalClassGivenTwice", H::kNothing, [](const HostileCase& c) {
         return Eval(c.world().root, c.world().pred) + " --classes Car,car"; }, 2, "'car' is given twice"},
      {"EvalOverlapsClassGivenTwice", H::kNothing, [](const HostileCase& c) {
         return Eval(c.world().root, c.world().pred) + " --overlaps 'Car:0.7,0.7,0.7;car:0.5,0.5,0.5'"; }, 2,
       "class 'car' is given twice"},
      {"RefineSidecarIsAFifo", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         std::filesystem::remove(det + "/000003.json");
         ::mkfifo((det + "/000003.json").c_str(), 0600);
         return Refine(c.world().root, det, c.Path("out")); }, 2, "000003.json: not a regular file"},
      {"RefineSidecarNegativeSigma", H::kNothing, [](const HostileCase& c) {
         const std::string det = c.CopyPred();
         c.Edit(det + "/000003.json", "\"depth_sigma\":", "\"depth_sigma\":-2,\"was\":");
         return Refine(c.world().root, det, c.Path("out")); }, 2, "depth_sigma must be > 0 (or -1: unknown)"},
      {"RefineSigmaGivenTwice", H::kNothing, [](const HostileCase& c) {
         return Refine(c.world().root, c.world().pred, c.Path("out")) + " --sigma ground=0.3 --sigma ground=0.5"; }, 2,
       "the term 'ground' is given twice"},
      {"RefineImageSizesIsDevZero", H::kNothing, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         std::filesystem::remove(root + "/training/image_sizes.txt");
         std::filesystem::create_symlink("/dev/zero", root + "/training/image_sizes.txt");
         std::filesystem::remove_all(root + "/training/image_2");
         return Refine(root, c.world().pred, c.Path("out")); }, 2, "not a regular file"},
      {"RefineEvalJsonIsTheUsersFile", H::kNothing, [](const HostileCase& c) {
         return "refine-eval --kitti-root " + c.world().root + " --split val --det-dir " + c.world().pred + " --out " +
                c.Path("r") + " --json " + c.Write("notes.json", "{}\n"); }, 2,
       "notes.json: the file there is not an earlier output of this kind"},
      {"CheckSubmissionIsDevZero", H::kNothing, [](const HostileCase&) { return std::string("check-submission /dev/zero"); },
       2, "/dev/zero: not a regular file"},
      {"MergePartIsAFifo", H::kNothing, [](const HostileCase& c) {
         const std::string part = c.CopyPred();
         std::filesystem::remove(part + "/000003.txt");
         ::mkfifo((part + "/000003.txt").c_str(), 0600);
         return "submit merge --parts " + part + " --split " + c.Write("s.txt", "000003\n000007\n") + " --out " +
                c.Path("s.zip"); }, 2, "not a regular file"},
      {"SynthScenesCameraNotFourNumbers", H::kNothing, [](const HostileCase& c) {
         return "synth scenes --frames 2 --size 400x160 --camera 400,400,200 --out " + c.Path("d"); }, 2, "--camera"},
      {"TrainConfigIsADirectory", H::kTraining, [](const HostileCase& c) {
         std::filesystem::create_directories(c.Path("config"));
         return "train --kitti-root " + c.world().root + " --train-split train --out " + c.Path("t") + " --config " +
                c.Path("config"); }, 2, "a directory, not a file"},
      {"TrainConfigKeyTwice", H::kTraining, [](const HostileCase& c) {
         return "train --kitti-root " + c.world().root + " --train-split train --out " + c.Path("t") + " --config " +
                c.Write("c.yaml", "trainer:\n  max_epoch: 1\n  max_epoch: 2\n"); }, 2, "'max_epoch' is given twice"},

      // ---- demo
      {"DemoOutHoldsOtherFiles", H::kNothing, [](const HostileCase& c) {
         c.Write("d/thesis.tex", "mine\n");
         return "demo --frames 8 --out " + c.Path("d"); }, 2, "did not write (e.g. thesis.tex)"},
      {"DemoTooFewFrames", H::kNothing, [](const HostileCase& c) {
         return "demo --frames 2 --out " + c.Path("d"); }, 2, "--frames: must be 4 or more"},

      // ---- train (the monolss-train program)
      {"TrainNegativeEpochs", H::kTraining, [](const HostileCase& c) {
         return "train --kitti-root " + c.world().root + " --train-split train --out " + c.Path("t") + " --epochs -1"; },
       2, "--epochs: must be 1 or more, got -1"},
      {"TrainZeroBatchSize", H::kTraining, [](const HostileCase& c) {
         return "train --kitti-root " + c.world().root + " --train-split train --out " + c.Path("t") + " --batch-size 0"; },
       2, "--batch-size: must be 1 or more, got 0"},
      {"TrainSplitWithMissingFiles", H::kTraining, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         std::filesystem::remove(root + "/training/label_2/000003.txt");
         return "train --kitti-root " + root + " --train-split train --val-split val --out " + c.Path("t"); },
       2, "--val-split"},
      {"TrainOutIsTheImages", H::kTraining, [](const HostileCase& c) {
         const std::string root = c.CopyRoot();
         return "train --kitti-root " + root + " --train-split train --out " + root + "/training/image_2"; },
       2, "the images of --kitti-root"},
      {"TrainConfigIsDevZero", H::kTraining, [](const HostileCase& c) {
         return "train --kitti-root " + c.world().root + " --train-split train --out " + c.Path("t") + " --config /dev/zero"; },
       2, "/dev/zero: not a regular file"},
      {"TrainConfigTooLarge", H::kTraining, [](const HostileCase& c) {
         return "train --kitti-root " + c.world().root + " --train-split train --out " + c.Path("t") + " --config " +
                c.Write("c.yaml", "# " + std::string(size_t{2} << 20, 'x') + "\n"); }, 2, "larger than 1024 kB"},
      {"TrainUnknownSetting", H::kTraining, [](const HostileCase& c) {
         return "train --kitti-root " + c.world().root + " --train-split train --out " + c.Path("t") + " --set trainer.nope=1"; },
       2, "trainer.nope"},
  };
  return cases;
}

void PrintTo(const Hostile& h, std::ostream* os) { *os << h.name; }

class HostileInput : public ::testing::TestWithParam<Hostile> {};

TEST_P(HostileInput, IsRefusedClearlyAndChangesNothing) {
  const Hostile& h = GetParam();
  if (h.needs != Hostile::kNothing) MONOLSS_REQUIRE_SHARED();
  if (h.needs == Hostile::kTraining && !std::filesystem::exists(std::string(MONOLSS_BINARY) + "-train")) {
    GTEST_SKIP() << "SKIPPED: this build has no monolss-train (MONOLSS_WITH_TORCH=OFF)";
  }
  const testing::HostileWorld& world = testing::World();
  HostileCase c;
  const std::string args = h.command(c);
  ASSERT_FALSE(::testing::Test::HasFailure()) << "the case's preparation failed";
  const auto world_before = testing::Snapshot(world.dir), case_before = testing::Snapshot(c.dir().path());

  const testing::RunResult r = testing::RunMonolss(args);

  EXPECT_EQ(r.exit_code, h.exit_code) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(h.message), std::string::npos) << "expected '" << h.message << "' in:\n" << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  EXPECT_EQ(testing::SnapshotDifference(world_before, testing::Snapshot(world.dir)), "");
  auto case_after = testing::Snapshot(c.dir().path());
  if (*h.new_output) {
    EXPECT_TRUE(case_after.count(h.new_output)) << h.new_output << " was not written";
    for (auto it = case_after.begin(); it != case_after.end();) {
      const bool inside = it->first == h.new_output || it->first.rfind(std::string(h.new_output) + "/", 0) == 0;
      it = inside ? case_after.erase(it) : std::next(it);
    }
  }
  EXPECT_EQ(testing::SnapshotDifference(case_before, case_after), "") << args;
}

INSTANTIATE_TEST_SUITE_P(AllCommands, HostileInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Hostile>& info) { return std::string(info.param.name); });

// Under `ulimit -v 4 GB`: inputs that would take unbounded memory end in a clear error (exit 2,
// never "internal error" or a signal), and a real run still fits. Not in a sanitizer build, whose
// shadow memory reserves terabytes of address space.
TEST(MemoryLimit, HostileInputsEndInAClearErrorAndARealRunFits) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "SKIPPED: a sanitizer build cannot run under ulimit -v";
#endif
  HostileCase c;
  const std::string image = c.world().root + "/training/image_2/000003.png";
  const std::string big_result = c.Write("det/000003.txt", std::string(size_t{65} << 20, 'x'));
  std::vector<std::pair<std::string, std::string>> cases = {  // arguments, message
      {"detect --weights w --image " + image + " --intrinsics 400,400,200,80 --input-size 8192 8192 --out " + c.Path("o"),
       "network input needs about"},
      {"detect --weights w --image " + image + " --camera /dev/zero --out " + c.Path("o"), "/dev/zero: not a regular file"},
      {"detect --weights /dev/zero --image " + image + " --intrinsics 400,400,200,80 --out " + c.Path("o"),
       "not a regular file (a FIFO, device or socket)"},
      {"detect --weights w --image " + c.Write("big.png", PngDeclaring(100000, 100000)) +
           " --intrinsics 400,400,200,80 --out " + c.Path("o"),
       "pixels allowed"},
      {Eval(c.world().root, c.Path("det")), "larger than 65536 kB"},
      {"refine --kitti-root " + c.world().root + " --split val --det-dir " + c.Path("det") + " --out " + c.Path("r"),
       "larger than 65536 kB"},
  };
  if (std::filesystem::exists(std::string(MONOLSS_BINARY) + "-train")) {
    cases.push_back({"train --kitti-root " + c.world().root + " --train-split train --out " + c.Path("t") +
                       " --config /dev/zero",
                   "/dev/zero: not a regular file"});
  }
  for (const auto& [args, message] : cases) {
    const testing::RunResult r = testing::RunCommand("ulimit -v 4194304; " + std::string(MONOLSS_BINARY) + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  }
  if (c.world().weights.empty()) GTEST_SKIP() << "SKIPPED: the real run needs ../shared";
  const testing::RunResult real = testing::RunCommand(
      "ulimit -v 4194304; " + std::string(MONOLSS_BINARY) + " detect --weights " + c.world().weights + " --kitti-root " +
      c.world().root + " --split val --threads 2 --out " + c.Path("real"));
  EXPECT_EQ(real.exit_code, 0) << real.output;
}

TEST(HostileInputTable, HasAtLeastEightyCasesOverEveryCommand) {
  EXPECT_GE(Cases().size(), 80u);
  for (const char* prefix : {"Eval", "Refine", "RefineEval", "Detect", "Submit", "Merge", "CheckSubmission",
                             "SynthScenes", "SynthPredictions", "FitErrors", "Demo", "Train"}) {
    int rows = 0;
    for (const Hostile& h : Cases()) rows += std::string(h.name).rfind(prefix, 0) == 0;
    EXPECT_GE(rows, 2) << "too few cases for " << prefix;
  }
}

}  // namespace
}  // namespace monolss
