// The frames `monolss detect` runs on, from a KITTI split, one image, a folder or list of
// images, or a video, each with its camera. Everything that can be checked before the network
// loads is: image files exist and are PNG or JPEG of a size the camera fits, ids are unique,
// the video opens and its frame size fits the camera.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "monolss/core/camera.h"
#include "monolss/core/image_io.h"

namespace monolss::pipeline {

struct FrameFile {
  std::string id, image_path;
  Camera camera;
};

struct SourceFrame {
  std::string id;
  cv::Mat image;  // 8-bit BGR
  Camera camera;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual int expected_frames() const = 0;  // -1: not known in advance
  virtual double frames_per_second() const = 0;
  // The next frame; nothing at the end. Throws monolss::Error for an unreadable frame.
  virtual std::optional<SourceFrame> Next() = 0;
  // The ids of the frames to come, where they are known before reading them (image files).
  virtual std::vector<std::string> KnownIds() const { return {}; }
  // After the end: why the source ended before its declared length (a truncated video), or empty.
  virtual std::string EndProblem() const { return ""; }
  // Frames delivered although their decoder reported errors (a lenient video source).
  virtual int damaged_frames() const { return 0; }
};

// Image files in order: each checked (exists, PNG or JPEG, at most max_pixels, camera valid for
// its size) from its header.
std::unique_ptr<FrameSource> ImageFrames(std::vector<FrameFile> files, int64_t max_pixels = kMaxImagePixels);

// The frames of a video: ids are the frame index (6 digits); every `every`-th frame from the
// first, at most `max_frames` (0: all). A frame whose decoding FFmpeg reported errors for ends the
// source there (EndProblem says so), or with `lenient` is delivered and counted.
std::unique_ptr<FrameSource> VideoFrames(const std::string& path, const Camera& camera, int every, int max_frames,
                                         bool lenient = false);

// The images of `--images`: a folder (its PNG and JPEG files by name; other files are skipped
// and listed in `skipped`) or a text file of image paths, one per line (relative to the file's
// folder; blank lines and '#' comments ignored). Ids are the file names without extension.
std::vector<FrameFile> ListImages(const std::string& folder_or_list, const Camera& camera,
                                  std::vector<std::string>* skipped);

// Every `every`-th frame of the list, at most `max_frames` (0: all).
std::vector<FrameFile> Subsample(std::vector<FrameFile> files, int every, int max_frames);

}  // namespace monolss::pipeline
