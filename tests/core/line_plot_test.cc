#include "monolss/core/line_plot.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "monolss/core/error.h"
#include "tests/core/test_support.h"

namespace monolss {
namespace {

TEST(LinePlot, DrawsEverySeriesAndSkipsWhatLogAxesCannotShow) {
  testing::ScratchDir dir;
  const std::vector<PlotSeries> series = {{"falls", {1, 2, 3}, {10, 1, 0.1}},
                                          {"has zero and NaN", {1, 2, 3}, {0, std::nan(""), 5}},
                                          {"empty", {}, {}}};
  const std::string path = dir.path() + "/plot.png";
  WriteLinePlot(path, "losses", "epoch", series, /*log_y=*/true);
  const cv::Mat image = cv::imread(path);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 800);
  EXPECT_EQ(image.rows, 500);
  // Not a blank canvas: the first series' colour (BGR 180,119,31) appears.
  cv::Mat mask;
  cv::inRange(image, cv::Scalar(170, 110, 20), cv::Scalar(190, 130, 45), mask);
  EXPECT_GT(cv::countNonZero(mask), 100);
  EXPECT_THROW(WriteLinePlot(dir.path() + "/no/such/dir/plot.png", "t", "x", series), Error);
}

}  // namespace
}  // namespace monolss
