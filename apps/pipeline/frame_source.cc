#include "monolss/apps/pipeline/frame_source.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "apps/video/file_kinds.h"
#include "apps/video/video_io.h"
#include "monolss/core/error.h"
#include "monolss/core/image_io.h"
#include "monolss/core/split.h"
#include "monolss/core/text_fields.h"
#include "monolss/nn/detect/camera_view.h"

namespace monolss::pipeline {

using apps::IsImageFileName;  // the video loader and file kinds: apps/video
using apps::OpenVideoReader;
using apps::VideoReader;
namespace {

namespace fs = std::filesystem;

// What the detector will check for each frame, before the weights load.
void CheckCamera(const Camera& camera, int width, int height, const std::string& source) {
  camera.CheckFor(width, height, source);
  if (const std::string problem = detect::DistortionProblem(camera, width, height); !problem.empty()) {
    throw Error(source + ": " + problem);
  }
}

class ImageFileSource : public FrameSource {
 public:
  ImageFileSource(std::vector<FrameFile> files, int64_t max_pixels) : files_(std::move(files)), max_pixels_(max_pixels) {
    std::set<std::string> ids;
    for (const FrameFile& f : files_) {
      if (!ids.insert(f.id).second) {
        throw Error(f.image_path + ": a second image with the id '" + f.id + "' (its outputs would replace the first's)");
      }
      if (!fs::exists(f.image_path)) throw Error(f.image_path + ": missing image of frame " + f.id);
      const auto [width, height] = ReadImageSize(f.image_path);
      CheckImagePixels(f.image_path, width, height, max_pixels);  // before the weights load
      CheckCamera(f.camera, width, height, f.image_path + ": the camera");
    }
  }
  int expected_frames() const override { return static_cast<int>(files_.size()); }
  double frames_per_second() const override { return 10; }  // KITTI's rate, for a video of pictures
  std::vector<std::string> KnownIds() const override {
    std::vector<std::string> ids;
    for (const FrameFile& f : files_) ids.push_back(f.id);
    return ids;
  }
  std::optional<SourceFrame> Next() override {
    if (next_ >= files_.size()) return std::nullopt;
    const FrameFile& f = files_[next_++];
    return SourceFrame{f.id, ReadImage(f.image_path, max_pixels_), f.camera};
  }

 private:
  std::vector<FrameFile> files_;
  int64_t max_pixels_;
  size_t next_ = 0;
};

class VideoSource : public FrameSource {
 public:
  VideoSource(const std::string& path, const Camera& camera, int every, int max_frames, bool lenient)
      : path_(path), camera_(camera), every_(every), max_frames_(max_frames), lenient_(lenient),
        reader_(OpenVideoReader(path)) {
    CheckCamera(camera_, reader_->width(), reader_->height(), path + ": the camera");
    if (reader_->declared_frames() == 0) throw Error(path + ": the video has no frames");
  }
  int expected_frames() const override {
    const int64_t declared = reader_->declared_frames();
    if (declared < 0) return -1;
    const int64_t n = (declared + every_ - 1) / every_;
    return static_cast<int>(max_frames_ > 0 ? std::min<int64_t>(n, max_frames_) : n);
  }
  double frames_per_second() const override {
    const double fps = reader_->frames_per_second();
    return (fps > 0 ? fps : 10) / every_;
  }
  std::optional<SourceFrame> Next() override {
    if (ended_ || (max_frames_ > 0 && delivered_ >= max_frames_)) return std::nullopt;
    // Frame `index_` is the next to read; skip up to the next multiple of `every`.
    while (index_ % every_ != 0) {
      if (!reader_->Skip()) return End();
      ++index_;
    }
    cv::Mat image;
    const int64_t errors_before = apps::FfmpegErrorCount();
    if (!reader_->Read(&image)) return End();
    if (apps::FfmpegErrorCount() > errors_before) {
      if (!lenient_) {  // like a truncated video: the frames before it are kept, and the run fails
        const std::string problem = path_ + ": frame " + std::to_string(index_) +
                                    " is damaged: FFmpeg could not decode it cleanly (" + apps::LastFfmpegError() +
                                    "); --lenient detects on what FFmpeg makes of such frames";
        if (delivered_ == 0) throw Error(problem);
        // A cut file ends in a damaged frame: then the cut is what to say.
        cv::Mat next;
        const std::string cut = reader_->Read(&next) ? "" : TruncationProblem();
        ended_ = true;
        end_problem_ = cut.empty() ? problem : cut;
        return std::nullopt;
      }
      ++damaged_;
    }
    if (image.cols != reader_->width() || image.rows != reader_->height() || image.type() != CV_8UC3) {
      throw Error(path_ + ": frame " + std::to_string(index_) + " is not an 8-bit colour frame of the video's size");
    }
    ++delivered_;
    return SourceFrame{FormatFrameId(index_++), image, camera_};
  }
  std::string EndProblem() const override { return end_problem_; }
  int damaged_frames() const override { return damaged_; }

 private:
  std::optional<SourceFrame> End() {
    ended_ = true;
    // Before anything is written: a run on a video without a single frame has no result.
    if (delivered_ == 0) throw Error(path_ + ": the video has no frames that can be read");
    end_problem_ = TruncationProblem();
    return std::nullopt;
  }

  // Empty unless the video ended at frame index_, well before its declared length. Containers
  // that estimate their length may be off by a frame or so; a damaged file is missing many.
  std::string TruncationProblem() const {
    const int64_t declared = reader_->declared_frames();
    if (declared > 0 && index_ < declared - std::max<int64_t>(1, declared / 100)) {
      return path_ + ": the video ends at frame " + std::to_string(index_) + " but its header declares " +
             std::to_string(declared) + " frames (a truncated or damaged file)";
    }
    return "";
  }

  std::string path_;
  Camera camera_;
  int every_, max_frames_;
  bool lenient_;
  std::unique_ptr<VideoReader> reader_;
  int64_t index_ = 0;
  int delivered_ = 0, damaged_ = 0;
  bool ended_ = false;
  std::string end_problem_;
};

}  // namespace

std::unique_ptr<FrameSource> ImageFrames(std::vector<FrameFile> files, int64_t max_pixels) {
  return std::make_unique<ImageFileSource>(std::move(files), max_pixels);
}

std::unique_ptr<FrameSource> VideoFrames(const std::string& path, const Camera& camera, int every, int max_frames,
                                         bool lenient) {
  if (every < 1) throw Error("--every must be at least 1");
  return std::make_unique<VideoSource>(path, camera, every, max_frames, lenient);
}

std::vector<FrameFile> ListImages(const std::string& folder_or_list, const Camera& camera,
                                  std::vector<std::string>* skipped) {
  std::vector<fs::path> paths;
  if (fs::is_directory(folder_or_list)) {
    for (const fs::directory_entry& entry : fs::directory_iterator(folder_or_list)) {
      if (!entry.is_regular_file()) continue;
      if (IsImageFileName(entry.path().string())) {
        paths.push_back(entry.path());
      } else if (entry.path().filename().string()[0] != '.') {
        skipped->push_back(entry.path().filename().string());
      }
    }
    std::sort(paths.begin(), paths.end());
    std::sort(skipped->begin(), skipped->end());
    if (paths.empty()) throw Error(folder_or_list + ": no PNG or JPEG images in this folder");
  } else {
    const std::string text = ReadTextFile(folder_or_list);
    const fs::path base = fs::path(folder_or_list).parent_path();
    const std::vector<std::string_view> lines = SplitLines(text);
    for (size_t n = 0; n < lines.size(); ++n) {
      std::string line(lines[n]);
      line.erase(0, line.find_first_not_of(" \t"));
      line.erase(line.find_last_not_of(" \t") + 1);
      if (line.empty() || line[0] == '#') continue;
      const fs::path path = fs::path(line).is_absolute() ? fs::path(line) : base / line;
      if (!IsImageFileName(path.string())) {
        ThrowLineError({folder_or_list, static_cast<int>(n + 1)}, "'" + line + "' is not a .png, .jpg or .jpeg image");
      }
      paths.push_back(path);
    }
    if (paths.empty()) throw Error(folder_or_list + ": the list names no images");
  }
  std::vector<FrameFile> files;
  for (const fs::path& path : paths) files.push_back({path.stem().string(), path.string(), camera});
  return files;
}

std::vector<FrameFile> Subsample(std::vector<FrameFile> files, int every, int max_frames) {
  if (every < 1) throw Error("--every must be at least 1");
  std::vector<FrameFile> kept;
  for (size_t i = 0; i < files.size(); i += every) {
    if (max_frames > 0 && static_cast<int>(kept.size()) >= max_frames) break;
    kept.push_back(std::move(files[i]));
  }
  return kept;
}

}  // namespace monolss::pipeline
