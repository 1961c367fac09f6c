// Writing a synthetic KITTI object root: training/{image_2,label_2,calib}, training/image_sizes.txt
// and ImageSets/{train,val,trainval}.txt (every 4th frame is in val; in sequences, every 4th
// sequence).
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
  // 0: independent scenes. N: short drives of N frames each (GenerateSequenceFrame); frame id k
  // is step k % N of sequence k / N.
  int sequence_length = 0;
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
