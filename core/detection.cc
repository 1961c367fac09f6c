#include "monolss/core/detection.h"

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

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

namespace {

// The first non-finite number of a detection, by name, or nullptr: a NaN box is never written
// (it would read back as a result line, or a "null" in the sidecar).
const char* NonFiniteField(const Detection& d) {
  const KittiObject& o = d.object;
  const std::pair<const char*, double> fields[] = {{"alpha", o.alpha},
                                                   {"x1", o.box.x1},
                                                   {"y1", o.box.y1},
                                                   {"x2", o.box.x2},
                                                   {"y2", o.box.y2},
                                                   {"h", o.box3d.h},
                                                   {"w", o.box3d.w},
                                                   {"l", o.box3d.l},
                                                   {"x", o.box3d.x},
                                                   {"y", o.box3d.y},
                                                   {"z", o.box3d.z},
                                                   {"ry", o.box3d.ry},
                                                   {"score", o.score.value_or(0)},
                                                   {"depth", d.depth},
                                                   {"depth_sigma", d.depth_sigma}};
  for (const auto& [name, value] : fields) {
    if (!std::isfinite(value)) return name;
  }
  if (d.samples) {
    for (int i = 0; i < kNumDepthSamples; ++i) {
      if (!std::isfinite(d.samples->depth[i])) return "samples.depth";
      if (!std::isfinite(d.samples->sigma[i])) return "samples.sigma";
      if (!std::isfinite(d.samples->selection[i])) return "samples.selection";
    }
  }
  return nullptr;
}

}  // namespace

void WriteDetections(const std::string& dir, const std::string& frame_id,
                     const std::vector<Detection>& detections, int decimals) {
  for (size_t i = 0; i < detections.size(); ++i) {
    if (const char* field = NonFiniteField(detections[i])) {
      throw Error(dir + "/" + frame_id + ".txt: object " + std::to_string(i + 1) + " (" +
                  detections[i].object.type + ") has a non-finite " + field +
                  ": not written (the detector's weights or input are broken)");
    }
  }
  std::string text;
  for (const Detection& d : detections) text += FormatLabelLine(d.object, decimals) + "\n";
  WriteFileAtomically(dir + "/" + frame_id + ".json", FormatSidecar(frame_id, detections));
  WriteFileAtomically(dir + "/" + frame_id + ".txt", text);
}

namespace {

// Sidecar fields are checked here, by name, so that errors say which object and field is wrong
// instead of passing on the JSON library's internal messages.
const nlohmann::json& Member(const nlohmann::json& object, const char* key, const std::string& where) {
  if (!object.is_object()) throw Error(where + ": must be a JSON object");
  const auto it = object.find(key);
  if (it == object.end()) throw Error(where + ": missing field " + key);
  return *it;
}

double Number(const nlohmann::json& object, const char* key, const std::string& where) {
  const nlohmann::json& value = Member(object, key, where);
  if (!value.is_number()) throw Error(where + ": " + key + " must be a number");
  return value.get<double>();
}

std::array<double, kNumDepthSamples> SampleValues(const nlohmann::json& samples, const char* key,
                                                  const std::string& where) {
  const nlohmann::json& list = Member(samples, key, where + ": samples");
  if (!list.is_array() || list.size() != kNumDepthSamples) {
    throw Error(where + ": samples." + key + " must be a list of " + std::to_string(kNumDepthSamples) + " numbers");
  }
  std::array<double, kNumDepthSamples> values{};
  for (int k = 0; k < kNumDepthSamples; ++k) {
    if (!list[k].is_number()) {
      throw Error(where + ": samples." + key + " value " + std::to_string(k + 1) + " must be a number");
    }
    values[k] = list[k].get<double>();
  }
  return values;
}

// "[json.exception.parse_error.101] parse error at line 1, ..." -> "parse error at line 1, ..."
std::string WithoutLibraryTag(const std::string& message) {
  const size_t end = message.find("] ");
  return message.rfind("[json.exception", 0) == 0 && end != std::string::npos ? message.substr(end + 2) : message;
}

}  // namespace

std::vector<Detection> ReadDetections(const std::string& result_path) {
  return ReadDetections(result_path, SidecarPath(result_path));
}

std::vector<Detection> ReadDetections(const std::string& result_path, const std::string& sidecar) {
  const std::string result_text = ReadTextFile(result_path);
  if (!std::filesystem::exists(sidecar)) return ParseDetections(result_text, result_path, nullptr, sidecar);
  const std::string sidecar_text = ReadTextFile(sidecar);
  return ParseDetections(result_text, result_path, &sidecar_text, sidecar);
}

std::vector<Detection> ParseDetections(std::string_view result_text, const std::string& result_path,
                                       const std::string* sidecar_text, const std::string& sidecar) {
  const std::vector<KittiObject> objects = ParseLabels(result_text, result_path, {LabelFormat::kResult, false});
  std::vector<Detection> detections(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) {
    detections[i].object = objects[i];
    detections[i].depth = objects[i].box3d.z;
  }
  if (sidecar_text == nullptr) return detections;

  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(*sidecar_text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(sidecar + ": not valid JSON (" + WithoutLibraryTag(e.what()) + ")");
  }
  if (!doc.is_object() || !doc.contains("schema") || doc["schema"] != "monolss.detections/1") {
    throw Error(sidecar + ": schema is not monolss.detections/1");
  }
  const std::string frame = std::filesystem::path(result_path).stem().string();
  const nlohmann::json& frame_field = Member(doc, "frame", sidecar);
  if (!frame_field.is_string() || frame_field.get<std::string>() != frame) {
    throw Error(sidecar + ": frame is " + frame_field.dump() + ", but it belongs to " + result_path +
                " (frame \"" + frame + "\"): a sidecar of another frame?");
  }
  const nlohmann::json& list = Member(doc, "objects", sidecar);
  if (!list.is_array()) throw Error(sidecar + ": objects must be a list");
  if (list.size() != detections.size()) {
    throw Error(sidecar + ": " + std::to_string(list.size()) + " objects, but " + result_path + " has " +
                std::to_string(detections.size()));
  }
  for (size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& o = list[i];
    const std::string where = sidecar + ": object " + std::to_string(i + 1);
    const nlohmann::json& line = Member(o, "line", where);
    const nlohmann::json& type = Member(o, "type", where);
    if (!line.is_number_integer() || line.get<int64_t>() != static_cast<int64_t>(i + 1) || !type.is_string() ||
        type.get<std::string>() != objects[i].type) {
      throw Error(where + ": does not describe line " + std::to_string(i + 1) + " of " + result_path + " (a " +
                  objects[i].type + ")");
    }
    Detection& d = detections[i];
    d.depth = Number(o, "depth", where);
    d.depth_sigma = Number(o, "depth_sigma", where);
    if (!std::isfinite(d.depth) || !(d.depth > 0)) throw Error(where + ": depth must be > 0");
    if (!std::isfinite(d.depth_sigma) || d.depth_sigma == 0 || (d.depth_sigma < 0 && d.depth_sigma != -1)) {
      throw Error(where + ": depth_sigma must be > 0 (or -1: unknown)");
    }
    if (!o.contains("samples")) continue;
    DepthSamples s;
    const nlohmann::json& j = o["samples"];
    s.depth = SampleValues(j, "depth", where);
    s.sigma = SampleValues(j, "sigma", where);
    s.selection = SampleValues(j, "selection", where);
    double selection_sum = 0;
    for (int k = 0; k < kNumDepthSamples; ++k) {
      const std::string at = where + ": sample " + std::to_string(k + 1);
      if (!std::isfinite(s.depth[k])) throw Error(at + ": depth is not finite");
      if (!std::isfinite(s.sigma[k]) || !(s.sigma[k] > 0)) throw Error(at + ": sigma must be > 0");
      if (!std::isfinite(s.selection[k]) || s.selection[k] < 0) throw Error(at + ": selection must be >= 0");
      selection_sum += s.selection[k];
    }
    if (!(selection_sum > 0)) throw Error(where + ": the selection probabilities are all 0");
    d.samples = s;
  }
  return detections;
}

}  // namespace monolss
