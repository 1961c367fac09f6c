#include "monolss/apps/pipeline/own_frames.h"

#include <filesystem>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

namespace monolss::pipeline {

void WriteOwnFrames(const std::string& dir, const Camera& camera,
                    const std::vector<std::pair<std::string, ImageSize>>& frames) {
  Camera pinhole = camera;
  pinhole.distortion.clear();
  WriteCalibrationFile(dir + "/" + kOwnCameraFile, CalibrationFromCamera(pinhole));
  WriteFileAtomically(dir + "/" + kImageSizesFile, FormatImageSizes(frames));
}

void CheckOwnFrameId(const std::string& id, const std::string& image_path) {
  if (HasControlCharacter(id)) {
    throw Error(EscapedName(image_path) + ": the image's name holds a control character, which no result file "
                "may carry; rename the image");
  }
  for (const std::string& taken : {std::string(kOwnCameraFile), std::string(kImageSizesFile)}) {
    if (id + ".txt" == taken) {
      throw Error(image_path + ": its results (" + id + ".txt) would replace the " + taken +
                  " that detect writes beside them for one's own frames; rename the image");
    }
  }
}

std::string OwnFramesFile(const std::string& dir, const char* name) {
  const std::string path = dir + "/" + name;
  if (!std::filesystem::exists(path)) {
    throw Error("--det-dir " + dir + " has no " + name + ": without --kitti-root, --det-dir must be what "
                "`monolss detect` wrote for --image, --images or --video (with " + kOwnCameraFile + " and " +
                kImageSizesFile + ")");
  }
  return path;
}

}  // namespace monolss::pipeline
