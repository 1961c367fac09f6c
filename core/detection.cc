#include "core/detection.h"

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text_fields.h"

namespace monolss {

std::string SidecarPath(const std::string& result_path) {
  return std::filesystem::path(result_path).replace_extension(".json").string();
}

std::string FormatSidecar(const std::string& frame_id, const std::vector<Detection>& detections) {
  nlohmann::json objects = nlohmann::json::array();
  for (size_t i = 0; i < detections.size(); ++i) {
    const Detection& d = detections[i];
    nlohmann::json o = {{"line", i + 1},
                        {"type", d.object.type},
                        {"score", d.object.score.value_or(0)},
                        {"depth", d.depth},
                        {"depth_sigma", d.depth_sigma}};
    if (d.samples) {
      o["samples"] = {{"depth", d.samples->depth},
                      {"sigma", d.samples->sigma},
                      {"selection", d.samples->selection}};
    }
    objects.push_back(std::move(o));
  }
  const nlohmann::json doc = {
      {"schema", "monolss.detections/1"}, {"frame", frame_id}, {"objects", std::move(objects)}};
  return doc.dump() + "\n";
}

void WriteDetections(const std::string& dir, const std::string& frame_id,
                     const std::vector<Detection>& detections, int decimals) {
  std::string text;
  for (const Detection& d : detections) text += FormatLabelLine(d.object, decimals) + "\n";
  WriteFileAtomically(dir + "/" + frame_id + ".json", FormatSidecar(frame_id, detections));
  WriteFileAtomically(dir + "/" + frame_id + ".txt", text);
}

namespace {

// A numeric field of a sidecar object, or an Error naming it.
double Number(const nlohmann::json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) throw Error(where + ": missing field " + key);
  if (!it->is_number()) throw Error(where + ": " + key + " must be a number");
  return it->get<double>();
}

}  // namespace

std::vector<Detection> ReadDetections(const std::string& result_path) {
  return ReadDetections(result_path, SidecarPath(result_path));
}

std::vector<Detection> ReadDetections(const std::string& result_path, const std::string& sidecar) {
  const std::vector<KittiObject> objects =
      ReadLabelFile(result_path, {LabelFormat::kResult, false});
  std::vector<Detection> detections(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) {
    detections[i].object = objects[i];
    detections[i].depth = objects[i].box3d.z;
  }
  if (!std::filesystem::exists(sidecar)) return detections;

  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(ReadTextFile(sidecar));
  } catch (const nlohmann::json::exception& e) {
    throw Error(sidecar + ": not valid JSON (" + e.what() + ")");
  }
  try {
    if (doc.value("schema", "") != "monolss.detections/1") {
      throw Error(sidecar + ": schema is not monolss.detections/1");
    }
    const nlohmann::json& list = doc.at("objects");
    if (list.size() != detections.size()) {
      throw Error(sidecar + ": " + std::to_string(list.size()) + " objects, but " + result_path +
                  " has " + std::to_string(detections.size()));
    }
    for (size_t i = 0; i < list.size(); ++i) {
      const nlohmann::json& o = list[i];
      const std::string where = sidecar + ": object " + std::to_string(i + 1);
      if (o.at("line").get<size_t>() != i + 1 || o.at("type").get<std::string>() != objects[i].type) {
        throw Error(where + ": does not describe line " + std::to_string(i + 1) + " of " +
                    result_path);
      }
      Detection& d = detections[i];
      d.depth = Number(o, "depth", where);
      d.depth_sigma = Number(o, "depth_sigma", where);
      if (!std::isfinite(d.depth) || !(d.depth > 0)) throw Error(where + ": depth must be > 0");
      if (!std::isfinite(d.depth_sigma) || d.depth_sigma == 0 ||
          (d.depth_sigma < 0 && d.depth_sigma != -1)) {
        throw Error(where + ": depth_sigma must be > 0 (or -1: unknown)");
      }
      if (o.contains("samples")) {
        DepthSamples s;
        const nlohmann::json& j = o.at("samples");
        for (const char* key : {"depth", "sigma", "selection"}) {
          if (j.at(key).size() != kNumDepthSamples) {
            throw Error(where + ": samples." + key + " must hold " +
                        std::to_string(kNumDepthSamples) + " values");
          }
        }
        s.depth = j.at("depth").get<std::array<double, kNumDepthSamples>>();
        s.sigma = j.at("sigma").get<std::array<double, kNumDepthSamples>>();
        s.selection = j.at("selection").get<std::array<double, kNumDepthSamples>>();
        double selection_sum = 0;
        for (int k = 0; k < kNumDepthSamples; ++k) {
          const std::string at = where + ": sample " + std::to_string(k + 1);
          if (!std::isfinite(s.depth[k])) throw Error(at + ": depth is not finite");
          if (!std::isfinite(s.sigma[k]) || !(s.sigma[k] > 0)) throw Error(at + ": sigma must be > 0");
          if (!std::isfinite(s.selection[k]) || s.selection[k] < 0) {
            throw Error(at + ": selection must be >= 0");
          }
          selection_sum += s.selection[k];
        }
        if (!(selection_sum > 0)) throw Error(where + ": the selection probabilities are all 0");
        d.samples = s;
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(sidecar + ": " + e.what());
  }
  return detections;
}

}  // namespace monolss
