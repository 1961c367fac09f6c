// What `monolss detect` writes beside the result files of one's own images or video, and
// `monolss refine` reads without a KITTI root: OUT/camera.txt (the boxes' camera as a KITTI
// calibration, without the lens distortion that detection removed) and OUT/image_sizes.txt (each
// frame's size, in the order of the frames).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "monolss/core/calibration.h"
#include "monolss/core/camera.h"
#include "monolss/core/image_sizes.h"

namespace monolss::pipeline {

inline constexpr char kOwnCameraFile[] = "camera.txt";

void WriteOwnFrames(const std::string& dir, const Camera& camera,
                    const std::vector<std::pair<std::string, ImageSize>>& frames);

// Throws Error when a frame id would write its results over these files (an image named
// camera.png or image_sizes.jpg): refused before anything runs, never overwritten.
void CheckOwnFrameId(const std::string& id, const std::string& image_path);

// DIR/camera.txt, or DIR/image_sizes.txt: throws Error saying what DIR must be when it is missing.
std::string OwnFramesFile(const std::string& dir, const char* name);

}  // namespace monolss::pipeline
