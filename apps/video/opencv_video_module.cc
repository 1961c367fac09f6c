// monolss_video.so: the videoio half of apps/video_io.h, loaded by the `monolss` program on
// first use (apps/video_io.cc). Its two entry points have C linkage so that dlsym finds them.
#include <atomic>
#include <cstdarg>
#include <cstdint>
#include <string>

#include <opencv2/videoio.hpp>
extern "C" {
#include <libavutil/log.h>
}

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

// FFmpeg's error lines, once a program routes its log here: counted, and handed to the sink.
std::atomic<int64_t> ffmpeg_errors{0};
std::atomic<void (*)(const char*)> ffmpeg_sink{nullptr};

void RouteFfmpegLine(void* context, int level, const char* format, va_list args) {
  if (level > AV_LOG_ERROR) return;  // warnings, information and debugging: dropped
  char message[1024];
  int print_prefix = 0;  // not FFmpeg's "[mjpeg @ 0x55...]": the component's name alone
  av_log_format_line(context, level, format, args, message, sizeof(message), &print_prefix);
  const AVClass* component = context ? *static_cast<AVClass**>(context) : nullptr;
  const std::string line = std::string(component ? component->item_name(context) : "FFmpeg") + ": " + message;
  ffmpeg_errors.fetch_add(1);
  if (auto sink = ffmpeg_sink.load()) sink(line.c_str());
}

}  // namespace
}  // namespace monolss::apps

extern "C" {

// FFmpeg's log is process-wide: only a program that owns its process calls this.
void monolss_route_ffmpeg_log(void (*sink)(const char* line)) {
  monolss::apps::ffmpeg_sink = sink;
  av_log_set_callback(monolss::apps::RouteFfmpegLine);
}

// FFmpeg's error lines since the log was routed here (0 when it is not).
int64_t monolss_ffmpeg_errors() { return monolss::apps::ffmpeg_errors.load(); }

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
