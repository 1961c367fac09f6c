// Reading and writing video files with OpenCV's videoio (FFmpeg). videoio loads ~220 shared
// libraries (~140 ms and ~60 MB at start), so it lives in a module, monolss_video.so, that the
// `monolss` program loads only when a command reads or writes a video.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace monolss::apps {

class VideoReader {
 public:
  virtual ~VideoReader() = default;
  // The next frame (8-bit BGR) into `frame`; false at the end of the stream.
  virtual bool Read(cv::Mat* frame) = 0;
  // Skips one frame without decoding it into an image; false at the end.
  virtual bool Skip() = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual double frames_per_second() const = 0;  // 0 when the file does not say
  virtual int64_t declared_frames() const = 0;   // the container's frame count; -1 when unknown
};

class VideoWriter {
 public:
  virtual ~VideoWriter() = default;
  virtual void Write(const cv::Mat& bgr_frame) = 0;  // every frame of the size it was opened with
  virtual void Close() = 0;                          // finishes the file
};

// FFmpeg's own log goes to stderr unless a program routes it here, which only a program that owns
// its process does (the `monolss` command; FFmpeg has one log per process, so the library and the
// Python module leave it alone). Routed, its error lines are counted and the last one kept, and
// nothing is printed: a frame that FFmpeg could not decode cleanly becomes our error.
void RouteFfmpegLog();
// FFmpeg's error lines since the log was routed (always 0 when it is not), and the last of them.
int64_t FfmpegErrorCount();
std::string LastFfmpegError();

// Throws monolss::Error naming the file when it cannot be opened as a video.
std::unique_ptr<VideoReader> OpenVideoReader(const std::string& path);
// The codec by the extension (IsVideoFileName, apps/file_kinds.h): .avi Motion-JPEG, .mp4 MPEG-4 part 2, .mkv Motion-JPEG.
// `container_path` chooses the format; the file written is `path` (e.g. a temporary name).
std::unique_ptr<VideoWriter> OpenVideoWriter(const std::string& path, const std::string& container_path,
                                             double frames_per_second, int width, int height);

// A video that appears at `target` only when complete: frames go to a temporary file beside it
// (same extension; removed if the run fails or is stopped), which Commit() moves into place.
class VideoFileOutput {
 public:
  VideoFileOutput(std::string target, double frames_per_second);
  ~VideoFileOutput();
  VideoFileOutput(const VideoFileOutput&) = delete;
  VideoFileOutput& operator=(const VideoFileOutput&) = delete;
  // Frames of another size than the first are resized to it.
  void Add(const cv::Mat& bgr_frame);
  void Commit();

 private:
  std::string target_, temporary_;
  double fps_;
  std::unique_ptr<VideoWriter> writer_;
  cv::Size size_;
};

}  // namespace monolss::apps
