// monolss_video.so: the videoio half of apps/video_io.h, loaded by the `monolss` program on
// first use (apps/video_io.cc). Its two entry points have C linkage so that dlsym finds them.
#include <opencv2/videoio.hpp>

#include "apps/video/video_io.h"

namespace monolss::apps {
namespace {

class OpenCvVideoReader : public VideoReader {
 public:
  explicit OpenCvVideoReader(const std::string& path) : capture_(path, cv::CAP_FFMPEG) {}
  bool is_open() const { return capture_.isOpened(); }
  bool Read(cv::Mat* frame) override { return capture_.read(*frame) && !frame->empty(); }
  bool Skip() override { return capture_.grab(); }
  int width() const override { return static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH)); }
  int height() const override { return static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT)); }
  double frames_per_second() const override {
    const double fps = capture_.get(cv::CAP_PROP_FPS);
    return fps > 0 && fps < 1000 ? fps : 0;
  }
  int64_t declared_frames() const override {
    const double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    return n > 0 ? static_cast<int64_t>(n) : -1;
  }

 private:
  mutable cv::VideoCapture capture_;
};

class OpenCvVideoWriter : public VideoWriter {
 public:
  OpenCvVideoWriter(const std::string& path, int fourcc, double fps, int width, int height)
      : writer_(path, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height)) {}
  bool is_open() const { return writer_.isOpened(); }
  void Write(const cv::Mat& frame) override { writer_.write(frame); }
  void Close() override { writer_.release(); }

 private:
  cv::VideoWriter writer_;
};

}  // namespace
}  // namespace monolss::apps

extern "C" {

// nullptr when the file cannot be opened.
monolss::apps::VideoReader* monolss_open_video_reader(const char* path) {
  auto* reader = new monolss::apps::OpenCvVideoReader(path);
  if (reader->is_open()) return reader;
  delete reader;
  return nullptr;
}

monolss::apps::VideoWriter* monolss_open_video_writer(const char* path, const char* fourcc, double fps,
                                                      int width, int height) {
  auto* writer = new monolss::apps::OpenCvVideoWriter(
      path, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps, width, height);
  if (writer->is_open()) return writer;
  delete writer;
  return nullptr;
}

}  // extern "C"
