// Writing a synthetic KITTI object root: training/{image_2,label_2,calib}, training/image_sizes.txt
// and ImageSets/{train,val,trainval}.txt (every 4th frame is in val).
#pragma once

#include <cstdint>
#include <string>

#include "monolss/core/synth/synth_scene.h"

namespace monolss::synth {

struct SynthDatasetOptions {
  int num_frames = 100;
  uint64_t seed = 0;
  int first_id = 0;  // frame ids are first_id, first_id + 1, ... (6 digits)
  int num_threads = 0;
  SynthSceneOptions scene;
  std::string preview_path;  // a contact sheet PNG of the first frames with labels drawn
  int preview_frames = 6;

  std::string Validate() const;
};

struct SynthDatasetSummary {
  int frames = 0;
  int objects = 0;   // labelled objects (not DontCare)
  int dontcare = 0;
  double seconds = 0;
};

SynthDatasetSummary WriteSynthDataset(const std::string& root, const SynthDatasetOptions& options);

}  // namespace monolss::synth
