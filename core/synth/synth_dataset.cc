#include "monolss/core/image_io.h"
#include "monolss/core/synth/synth_dataset.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>


#include "monolss/core/atomic_file.h"
#include "monolss/core/image_sizes.h"
#include "monolss/core/error.h"
#include "monolss/core/label_drawing.h"
#include "monolss/core/parallel.h"
#include "monolss/core/png_encoder.h"
#include "monolss/core/split.h"
#include "monolss/core/synth/synth_render.h"

namespace monolss::synth {
namespace {

void WritePng(const std::string& path, const cv::Mat& image) {
  WriteFileAtomically(path, EncodePngFast(image));
}

}  // namespace

std::string SynthDatasetOptions::Validate() const {
  if (num_frames < 1 || num_frames > 1000000) return "frames must be 1..1000000";
  if (first_id < 0 || first_id + num_frames > 1000000) return "ids must fit in 6 digits";
  if (sequence_length < 0 || sequence_length > 10000) return "sequence length must be 0..10000 frames";
  return scene.Validate();
}

SynthDatasetSummary WriteSynthDataset(const std::string& root, const SynthDatasetOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty()) {
    throw Error("synthetic scenes: " + problem);
  }
  const auto start = std::chrono::steady_clock::now();
  const std::string training = root + "/training";
  for (const char* dir : {"/image_2", "/label_2", "/calib"}) EnsureDirectory(training + dir);
  EnsureDirectory(root + "/ImageSets");

  const int n = options.num_frames;
  std::vector<int> widths(n), heights(n);
  std::atomic<int> objects{0}, dontcare{0};
  const int preview_count = options.preview_path.empty() ? 0 : std::min(options.preview_frames, n);
  std::vector<cv::Mat> previews(preview_count);
  ParallelFor(n, options.num_threads, [&](int i) {
    const int frame = options.first_id + i;
    const std::string id = FormatFrameId(frame);
    const int length = options.sequence_length;
    const SynthScene scene = length > 0 ? GenerateSequenceFrame(options.seed, frame / length, frame % length, options.scene)
                                        : GenerateScene(options.seed, frame, options.scene);
    cv::Mat image = RenderScene(scene);
    WritePng(training + "/image_2/" + id + ".png", image);
    WriteLabelFile(training + "/label_2/" + id + ".txt", scene.labels);
    WriteCalibrationFile(training + "/calib/" + id + ".txt", scene.calib);
    widths[i] = scene.width;
    heights[i] = scene.height;
    for (const KittiObject& l : scene.labels) (l.type == "DontCare" ? dontcare : objects)++;
    if (i < preview_count) {
      DrawLabels(scene.labels, scene.calib.P2(), &image);
      previews[i] = image;
    }
  });

  std::string train, val, trainval;
  std::vector<std::pair<std::string, ImageSize>> sizes;
  for (int i = 0; i < n; ++i) {
    const int frame = options.first_id + i;
    const std::string id = FormatFrameId(frame);
    const int unit = options.sequence_length > 0 ? frame / options.sequence_length : frame;
    (unit % 4 == 3 ? val : train) += id + "\n";
    trainval += id + "\n";
    sizes.push_back({id, {widths[i], heights[i]}});
  }
  WriteFileAtomically(root + "/ImageSets/train.txt", train);
  WriteFileAtomically(root + "/ImageSets/val.txt", val);
  WriteFileAtomically(root + "/ImageSets/trainval.txt", trainval);
  WriteFileAtomically(training + "/" + kImageSizesFile, FormatImageSizes(sizes));
  if (preview_count > 0) WriteImage(options.preview_path, ContactSheet(previews), 88);  // PNG or JPEG

  SynthDatasetSummary summary;
  summary.frames = n;
  summary.objects = objects;
  summary.dontcare = dontcare;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace monolss::synth
