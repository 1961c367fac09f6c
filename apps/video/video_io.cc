#include "apps/video/video_io.h"

#include "apps/video/file_kinds.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>

#include <opencv2/imgproc.hpp>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/interrupt_cleanup.h"

namespace monolss::apps {
namespace {

namespace fs = std::filesystem;

using OpenReaderFn = VideoReader* (*)(const char*);
using OpenWriterFn = VideoWriter* (*)(const char*, const char*, double, int, int);
using RouteLogFn = void (*)(void (*)(const char*));
using ErrorCountFn = int64_t (*)();

struct VideoModule {
  OpenReaderFn open_reader = nullptr;
  OpenWriterFn open_writer = nullptr;
  RouteLogFn route_log = nullptr;
  ErrorCountFn error_count = nullptr;
};

// FFmpeg's routed log: the last error line, for messages.
std::mutex last_ffmpeg_error_mutex;
std::string last_ffmpeg_error;
bool ffmpeg_log_routed = false;  // by the program, before or after the module loads
const VideoModule* loaded_module = nullptr;

void KeepFfmpegError(const char* line) {
  std::lock_guard<std::mutex> lock(last_ffmpeg_error_mutex);
  last_ffmpeg_error = line;
  while (!last_ffmpeg_error.empty() && (last_ffmpeg_error.back() == '\n' || last_ffmpeg_error.back() == ' ')) {
    last_ffmpeg_error.pop_back();
  }
}

// The folder of the library holding this loader (the program itself in a static build).
fs::path LoaderDir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&LoaderDir), &info) == 0 || info.dli_fname == nullptr) return {};
  return fs::path(info.dli_fname).parent_path();
}

// Beside the program or this loader's library (the build tree), or in the installed library
// folder (PREFIX/lib/monolss), so that the Python module finds it as the program does.
const VideoModule& Module() {
  static VideoModule module;
  static std::once_flag once;
  static std::string problem;
  std::call_once(once, [] {
    std::error_code ec;
    const fs::path exe_dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
    std::string tried;
    const fs::path loader_dir = LoaderDir();
    for (const fs::path& candidate : {exe_dir / "monolss_video.so", exe_dir / MONOLSS_VIDEO_MODULE_FROM_BIN,
                                      loader_dir / "monolss_video.so", loader_dir / "monolss" / "monolss_video.so"}) {
      void* handle = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        tried += std::string(tried.empty() ? "" : "; ") + dlerror();
        continue;
      }
      module.open_reader = reinterpret_cast<OpenReaderFn>(dlsym(handle, "monolss_open_video_reader"));
      module.open_writer = reinterpret_cast<OpenWriterFn>(dlsym(handle, "monolss_open_video_writer"));
      module.route_log = reinterpret_cast<RouteLogFn>(dlsym(handle, "monolss_route_ffmpeg_log"));
      module.error_count = reinterpret_cast<ErrorCountFn>(dlsym(handle, "monolss_ffmpeg_errors"));
      if (module.open_reader && module.open_writer && module.route_log && module.error_count) {
        if (ffmpeg_log_routed) module.route_log(KeepFfmpegError);
        loaded_module = &module;
        return;
      }
      tried += "; " + candidate.string() + ": not monolss's video module";
    }
    problem = "video support is not available (monolss_video.so: " + tried + ")";
  });
  if (!module.open_reader) throw Error(problem);
  return module;
}

}  // namespace

void RouteFfmpegLog() {
  ffmpeg_log_routed = true;  // Module() routes it when it loads
  if (loaded_module) loaded_module->route_log(KeepFfmpegError);
}

int64_t FfmpegErrorCount() {
  const VideoModule& module = Module();
  return module.error_count ? module.error_count() : 0;
}

std::string LastFfmpegError() {
  std::lock_guard<std::mutex> lock(last_ffmpeg_error_mutex);
  return last_ffmpeg_error;
}

std::unique_ptr<VideoReader> OpenVideoReader(const std::string& path) {
  if (!fs::is_regular_file(path)) throw Error(path + ": no such video file");
  VideoReader* reader = Module().open_reader(path.c_str());
  if (!reader) throw Error(path + ": cannot be read as a video (FFmpeg could not open it: damaged, or not a video)");
  return std::unique_ptr<VideoReader>(reader);
}

std::unique_ptr<VideoWriter> OpenVideoWriter(const std::string& path, const std::string& container_path,
                                             double fps, int width, int height) {
  if (!IsVideoFileName(container_path)) throw Error(container_path + ": expected a .avi, .mp4 or .mkv video name");
  const std::string ext = LowercaseExtension(container_path);
  const char* fourcc = ext == ".mp4" ? "mp4v" : "MJPG";
  VideoWriter* writer = Module().open_writer(path.c_str(), fourcc, fps, width, height);
  if (!writer) throw Error(container_path + ": cannot write a " + ext + " video here (FFmpeg refused to open it)");
  return std::unique_ptr<VideoWriter>(writer);
}

VideoFileOutput::VideoFileOutput(std::string target, double fps) : target_(std::move(target)), fps_(fps) {
  temporary_ = TemporarySibling(target_);
  RegisterTemporaryPath(temporary_);
}

VideoFileOutput::~VideoFileOutput() {
  if (temporary_.empty()) return;
  writer_.reset();
  std::error_code ec;
  fs::remove(temporary_, ec);
  UnregisterTemporaryPath(temporary_);
}

void VideoFileOutput::Add(const cv::Mat& frame) {
  if (!writer_) {
    size_ = frame.size();
    writer_ = OpenVideoWriter(temporary_, target_, fps_, size_.width, size_.height);
  }
  if (frame.size() == size_) {
    writer_->Write(frame);
  } else {
    cv::Mat resized;
    cv::resize(frame, resized, size_, 0, 0, cv::INTER_AREA);
    writer_->Write(resized);
  }
}

void VideoFileOutput::Commit() {
  if (!writer_) return;
  writer_->Close();
  writer_.reset();
  fs::rename(temporary_, target_);
  UnregisterTemporaryPath(temporary_);
  temporary_.clear();
}

}  // namespace monolss::apps
