// monolss::detect::Detector end to end, without LibTorch: from the PNG and calib files to the
// official detection files, thresholds, batches, bad options and weights, and thread counts.
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "monolss/core/calibration.h"
#include "monolss/core/camera.h"
#include "monolss/core/error.h"
#include "monolss/core/kitti_label.h"
#include "monolss/nn/detect/detector.h"
#include "monolss/nn/detect/internal/thread_scope.h"
#include "monolss/nn/detect/memory_estimate.h"
#include "tests/core/test_support.h"
#include "tests/nn/fixture_tensors.h"

namespace monolss::detect {
namespace {

using testing::FixturePath;

std::string Kitti(const std::string& relative) { return testing::SharedDir() + "/kitti/training/" + relative; }

DetectorOptions FixtureOptions(double threshold, int threads = 2) {
  DetectorOptions options;
  options.weights_path = FixturePath("checkpoint_zip.pth");
  options.num_threads = threads;
  options.score_threshold = threshold;
  options.convolutions = ConvolutionAlgorithm::kOwnWinograd;  // fixed, not timed at load
  return options;
}

// Through the virtual camera, end to end: padding the image with black and moving the principal
// point by the padding leaves the network input unchanged (the view lies inside the image: a
// 600 px focal is enlarged 1.2 times), so the 3D boxes stay and the 2D boxes, reported in the
// user's pixels, move by exactly the padding.
TEST(Detector, VirtualCameraReportsBoxesInTheUsersPixels) {
  MONOLSS_REQUIRE_SHARED();
  const Detector detector(FixtureOptions(0.05));
  const cv::Mat image = cv::imread(Kitti("image_2/000001.png"));
  const Camera camera = ParseIntrinsics("600,600,609.5593,172.854");
  ASSERT_TRUE(detector.ViewFor(camera, image.cols, image.rows).is_virtual);
  cv::Mat padded;
  cv::copyMakeBorder(image, padded, 16, 0, 32, 0, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  Camera shifted = camera;
  shifted.cx += 32;
  shifted.cy += 16;
  const std::vector<Detection> a = detector.Detect(image, camera), b = detector.Detect(padded, shifted);
  ASSERT_GT(a.size(), 0u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(b[i].object.box.x1, a[i].object.box.x1 + 32, 1e-6) << i;
    EXPECT_NEAR(b[i].object.box.y2, a[i].object.box.y2 + 16, 1e-6) << i;
    EXPECT_NEAR(b[i].object.box3d.z, a[i].object.box3d.z, 1e-6) << i;
    EXPECT_NEAR(b[i].object.box3d.x, a[i].object.box3d.x, 1e-6) << i;
  }
}

// The sample map of a distorted camera is kept between calls: a second camera gets its own.
TEST(Detector, EachDistortedCameraGetsItsOwnSampleMap) {
  MONOLSS_REQUIRE_SHARED();
  const cv::Mat image = cv::imread(Kitti("image_2/000002.png"));
  Camera first = ParseIntrinsics("900,900,620,180"), second = first;
  first.distortion = {-0.25, 0.05, 0, 0};
  second.distortion = {0.2, -0.05, 0, 0};
  const Detector reused(FixtureOptions(0.05)), fresh(FixtureOptions(0.05));
  const std::vector<Detection> once = reused.Detect(image, first);
  const std::vector<Detection> after = reused.Detect(image, second), alone = fresh.Detect(image, second);
  ASSERT_GT(alone.size(), 0u);
  ASSERT_EQ(after.size(), alone.size());
  for (size_t i = 0; i < alone.size(); ++i) EXPECT_EQ(after[i].object.box3d.z, alone[i].object.box3d.z) << i;
  EXPECT_FALSE(once.size() == alone.size() && once[0].object.box3d.z == alone[0].object.box3d.z);
}

// Our preprocessing, engine and decoding give the official detection files (the %.6f ones) and
// the official threshold counts.
// With oneDNN's direct convolutions and with the engine's own Winograd (FixtureOptions).
class DetectorAlgorithms : public ::testing::TestWithParam<ConvolutionAlgorithm> {};

TEST_P(DetectorAlgorithms, ReproducesTheOfficialDetectionsFromThePng) {
  MONOLSS_REQUIRE_SHARED();
  DetectorOptions all = FixtureOptions(0), passing_only = FixtureOptions(0.065);
  all.convolutions = passing_only.convolutions = GetParam();
  const Detector detector(all);
  const Detector strict(passing_only);
  const std::map<std::string, size_t> counts_at_0065 = {{"000001", 6}, {"000002", 9}, {"000004", 18}};
  for (const auto& [id, count_0065] : counts_at_0065) {
    const cv::Mat image = cv::imread(Kitti("image_2/" + id + ".png"));
    const Calibration calib = ReadCalibrationFile(Kitti("calib/" + id + ".txt"));
    const std::vector<Detection> dets = detector.Detect(image, calib);
    const std::vector<KittiObject> want =
        ReadLabelFile(FixturePath("dets_" + id + "_thr0.txt"), {LabelFormat::kResult, false});
    ASSERT_EQ(dets.size(), want.size()) << id;
    for (size_t i = 0; i < want.size(); ++i) {
      const KittiObject& g = dets[i].object;
      const KittiObject& w = want[i];
      EXPECT_EQ(g.type, w.type) << id << " " << i;
      const double got[13] = {g.alpha, g.box.x1, g.box.y1, g.box.x2, g.box.y2, g.box3d.h, g.box3d.w,
                              g.box3d.l, g.box3d.x, g.box3d.y, g.box3d.z, g.box3d.ry, *g.score};
      const double exp[13] = {w.alpha, w.box.x1, w.box.y1, w.box.x2, w.box.y2, w.box3d.h, w.box3d.w,
                              w.box3d.l, w.box3d.x, w.box3d.y, w.box3d.z, w.box3d.ry, *w.score};
      for (int c = 0; c < 13; ++c) EXPECT_NEAR(got[c], exp[c], 2e-4) << id << " row " << i << " col " << c;
      ASSERT_TRUE(dets[i].samples.has_value());
      EXPECT_NEAR(dets[i].depth, g.box3d.z, 1e-9);
      EXPECT_GT(dets[i].depth_sigma, 0);
      double selection = 0;
      for (double p : dets[i].samples->selection) selection += p;
      EXPECT_NEAR(selection, 1.0, 1e-5);
    }
    // Above a threshold only the passing peaks run the RoI stage: the same detections, with the
    // same per-sample extras, as the rows of the unthresholded run that pass it.
    const std::vector<Detection> passing = strict.Detect(image, calib);
    ASSERT_EQ(passing.size(), count_0065) << id;
    EXPECT_EQ(ReadLabelFile(FixturePath("dets_" + id + "_thr0.065.txt"), {LabelFormat::kResult, false}).size(),
              count_0065);
    size_t i = 0;  // the passing detections come in the order of the full run's rows
    for (const Detection& p : passing) {
      while (i < dets.size() && std::abs(*dets[i].object.score - *p.object.score) > 1e-6) ++i;
      ASSERT_LT(i, dets.size()) << id << ": a detection above the threshold that the full run lacks";
      const Detection& d = dets[i++];
      // The heads' matrix products round differently with fewer rows: float rounding only.
      EXPECT_NEAR(p.object.box3d.z, d.object.box3d.z, 1e-5) << id;
      EXPECT_NEAR(p.object.box.x1, d.object.box.x1, 1e-4) << id;
      EXPECT_NEAR(p.object.box3d.ry, d.object.box3d.ry, 1e-5) << id;
      for (int s = 0; s < 49; ++s) {
        EXPECT_NEAR(p.samples->depth[s], d.samples->depth[s], 1e-4) << id << " sample " << s;
        EXPECT_NEAR(p.samples->sigma[s], d.samples->sigma[s], 1e-5) << id << " sample " << s;
        EXPECT_NEAR(p.samples->selection[s], d.samples->selection[s], 1e-6) << id << " sample " << s;
      }
    }
    // The official default threshold: no peak of these near-untrained weights reaches 0.2.
    EXPECT_TRUE(Detector(FixtureOptions(0.2)).Detect(image, calib).empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Convolutions, DetectorAlgorithms,
                         ::testing::Values(ConvolutionAlgorithm::kDirect, ConvolutionAlgorithm::kOwnWinograd),
                         [](const ::testing::TestParamInfo<ConvolutionAlgorithm>& info) {
                           return info.param == ConvolutionAlgorithm::kDirect ? "Direct" : "OwnWinograd";
                         });

TEST(Detector, BatchesGiveEachImageItsOwnDetections) {
  MONOLSS_REQUIRE_SHARED();
  const Detector detector(FixtureOptions(0.065));
  std::vector<cv::Mat> images;
  std::vector<Calibration> calibs;
  for (const std::string id : {"000004", "000001"}) {
    images.push_back(cv::imread(Kitti("image_2/" + id + ".png")));
    calibs.push_back(ReadCalibrationFile(Kitti("calib/" + id + ".txt")));
  }
  const std::vector<std::vector<Detection>> together = detector.DetectBatch(images, calibs);
  ASSERT_EQ(together.size(), 2u);
  EXPECT_EQ(together[0].size(), 18u);
  EXPECT_EQ(together[1].size(), 6u);
  for (size_t b = 0; b < 2; ++b) {
    const std::vector<Detection> alone = detector.Detect(images[b], calibs[b]);  // the graph is rebuilt for 1
    ASSERT_EQ(together[b].size(), alone.size()) << b;
    for (size_t i = 0; i < alone.size(); ++i) {
      EXPECT_NEAR(together[b][i].object.box3d.z, alone[i].object.box3d.z, 1e-5) << b << " " << i;
      EXPECT_NEAR(*together[b][i].object.score, *alone[i].object.score, 1e-6) << b << " " << i;
      EXPECT_NEAR(together[b][i].samples->depth[24], alone[i].samples->depth[24], 1e-4) << b << " " << i;
    }
  }
  EXPECT_THROW(detector.DetectBatch(images, {calibs[0]}), Error);
  EXPECT_THROW(detector.Detect(cv::Mat(), calibs[0]), Error);
  EXPECT_THROW(detector.Detect(cv::Mat(10, 10, CV_8UC1), calibs[0]), Error);
}

TEST(Detector, RejectsBadOptionsAndWeights) {
  MONOLSS_REQUIRE_SHARED();
  DetectorOptions options;
  EXPECT_THROW(Detector{options}, Error);  // no weights
  options.weights_path = FixturePath("pickle_features_zip.pth");
  EXPECT_THROW(Detector{options}, Error);  // not MonoLSS weights
  options.weights_path = FixturePath("README.md");
  EXPECT_THROW(Detector{options}, Error);  // not a checkpoint
  options.weights_path = FixturePath("checkpoint_zip.pth");
  options.input_width = 640;  // a model trained at another size
  EXPECT_EQ(options.Validate(), "");
  options.input_width = 650;
  EXPECT_NE(options.Validate().find("multiples of 32"), std::string::npos);
  options.input_width = 1280;
  options.roi_size = 5;
  EXPECT_NE(options.Validate().find("7x7"), std::string::npos);
  options.roi_size = 7;
  options.class_mean_sizes[1][2] = -3.9;
  EXPECT_NE(options.Validate().find("mean sizes"), std::string::npos);
}

// In a child whose address space may grow by 1 GB more (as under `ulimit -v`; the test process
// itself keeps no limit): 0 when the estimate passes 1280x384 and refuses 4096x4096, by itself
// and in the detector before the weights are opened.
int RefusalUnderALimit() {
  int64_t size_pages = 0;
  std::ifstream("/proc/self/statm") >> size_pages;
  const rlim_t bytes = static_cast<rlim_t>(size_pages * ::sysconf(_SC_PAGESIZE)) + (rlim_t{1} << 30);
  const rlimit limit{bytes, bytes};
  if (::setrlimit(RLIMIT_AS, &limit) != 0) return 3;
  if (!detect::InputMemoryProblem(1280, 384).empty()) return 4;
  if (detect::InputMemoryProblem(4096, 4096).find("a 4096 x 4096 network input needs about 4.42 GB, more than the ") != 0) {
    return 5;
  }
  detect::DetectorOptions o;
  o.weights_path = "/nonexistent.pth";
  o.input_width = o.input_height = 4096;
  try {
    detect::Detector detector(o);
  } catch (const Error& e) {
    return std::string(e.what()).find("detector: a 4096 x 4096 network input") == 0 ? 0 : 6;
  }
  return 7;
}

TEST(InputMemory, AnInputSizeBeyondWhatTheProcessCanHaveIsRefusedBeforeLoading) {
  // Peak RSS of monolss detect --threshold 0 (50 RoIs): 403,132 KiB.
  EXPECT_NEAR(static_cast<double>(detect::EstimatedDetectorBytes(1280, 384)), 403132e3 * 1.024, 30e6);
  EXPECT_GT(detect::EstimatedDetectorBytes(8192, 8192), int64_t{13} << 30);
  EXPECT_EXIT(std::_Exit(RefusalUnderALimit()), ::testing::ExitedWithCode(0), "");
}

// A thread count applies to the calling thread only while the scope lasts: another thread's
// count is untouched, and the caller's comes back.
TEST(ThreadScope, SetsTheCallingThreadsCountOnlyAndRestoresIt) {
  const int before = omp_get_max_threads();
  int inside_a = 0, inside_b = 0, after_b = 0;
  std::thread other([&] {
    const ThreadScope scope(1);
#pragma omp parallel
    {
#pragma omp single
      inside_b = omp_get_num_threads();
    }
  });
  {
    const ThreadScope scope(3);
#pragma omp parallel
    {
#pragma omp single
      inside_a = omp_get_num_threads();
    }
  }
  other.join();
  std::thread fresh([&] { after_b = omp_get_max_threads(); });
  fresh.join();
  EXPECT_EQ(inside_a, 3);
  EXPECT_EQ(inside_b, 1);
  EXPECT_EQ(omp_get_max_threads(), before);
  EXPECT_EQ(after_b, before);  // new threads still start from the process default
}

// Two detectors with different thread counts, used at the same time from two threads: each
// gives the same detections as alone, and neither changes its caller's OpenMP setting.
TEST(Detector, TwoDetectorsWithTheirOwnThreadCountsInOneProcess) {
  MONOLSS_REQUIRE_SHARED();
  const Detector one(FixtureOptions(0.065, 1)), two(FixtureOptions(0.065, 2));
  const cv::Mat image = cv::imread(Kitti("image_2/000004.png"));
  const Calibration calib = ReadCalibrationFile(Kitti("calib/000004.txt"));
  const std::vector<Detection> want = two.Detect(image, calib);
  std::vector<Detection> got_one, got_two;
  int threads_after_one = 0, threads_after_two = 0;
  std::thread a([&] {
    omp_set_num_threads(5);  // this thread's own setting, which the detector must leave alone
    for (int i = 0; i < 2; ++i) got_one = one.Detect(image, calib);
    threads_after_one = omp_get_max_threads();
  });
  std::thread b([&] {
    omp_set_num_threads(7);
    for (int i = 0; i < 2; ++i) got_two = two.Detect(image, calib);
    threads_after_two = omp_get_max_threads();
  });
  a.join();
  b.join();
  EXPECT_EQ(threads_after_one, 5);
  EXPECT_EQ(threads_after_two, 7);
  ASSERT_EQ(got_one.size(), want.size());
  ASSERT_EQ(got_two.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(got_one[i].object.box3d.z, want[i].object.box3d.z, 1e-4);  // 1 vs 2 threads: rounding
    EXPECT_EQ(got_two[i].object.box3d.z, want[i].object.box3d.z);
  }
}

}  // namespace
}  // namespace monolss::detect
