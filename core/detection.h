// A detection as every stage after the network sees it: the KITTI result line (class, score,
// 2D box, 3D box, alpha) plus what a monocular depth estimate knows about itself: the selected
// depth and its sigma, and MonoLSS's 49 per-sample depths, sigmas and selection probabilities.
// On disk: DIR/<id>.txt (KITTI, 16 fields) and beside it DIR/<id>.json, the sidecar:
//   {"schema": "monolss.detections/1", "frame": "<id>",
//    "objects": [{"line": 1, "type": "Car", "score": 0.83, "depth": 23.1, "depth_sigma": 0.9,
//                 "samples": {"depth": [49], "sigma": [49], "selection": [49]}}, ...]}
// "line" is the 1-based line of the object in the .txt; "samples" may be absent.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "monolss/core/kitti_label.h"

namespace monolss {

inline constexpr int kNumDepthSamples = 49;  // MonoLSS's 7x7 RoI samples

struct DepthSamples {
  std::array<double, kNumDepthSamples> depth{};
  std::array<double, kNumDepthSamples> sigma{};
  std::array<double, kNumDepthSamples> selection{};  // LSS selection probabilities
};

struct Detection {
  KittiObject object;      // object.score is set
  double depth = 0;        // the depth estimate (z of the 3D centre), metres
  double depth_sigma = -1; // its standard deviation; < 0 when unknown
  std::optional<DepthSamples> samples;
};

std::string SidecarPath(const std::string& result_path);  // x/000001.txt -> x/000001.json

std::string FormatSidecar(const std::string& frame_id, const std::vector<Detection>& detections);

// Writes DIR/<id>.txt and DIR/<id>.json atomically. Geometry with `decimals` decimals (KITTI's
// 2 by default), score with at least 4.
void WriteDetections(const std::string& dir, const std::string& frame_id,
                     const std::vector<Detection>& detections, int decimals = 2);

// Reads DIR/<id>.txt and, when present, its sidecar; the sidecar must describe exactly the
// objects of the .txt (same count and types), else Error names the file and object.
// Sidecar values are checked: depth > 0, depth_sigma > 0 or -1, finite samples with sigma > 0
// and selection >= 0 (not all 0); a null, missing or non-numeric field is an Error too.
std::vector<Detection> ReadDetections(const std::string& result_path);
// The same with the sidecar at another path (used when it exists).
std::vector<Detection> ReadDetections(const std::string& result_path, const std::string& sidecar_path);
// The same from memory: the texts of the result file and of its sidecar (nullptr: none); the
// paths name them in errors (the sidecar's frame must be the result file's name).
std::vector<Detection> ParseDetections(std::string_view result_text, const std::string& result_path,
                                       const std::string* sidecar_text, const std::string& sidecar_path);

}  // namespace monolss
