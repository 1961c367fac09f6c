#include "monolss/core/eval/eval_report.h"

#include <cctype>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "monolss/core/atomic_file.h"

namespace monolss::eval {
namespace {

std::string Lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Format(const char* format, double a, double b, double c) {
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

}  // namespace

std::string FormatEvalTable(const EvalResult& result) {
  static const char* kRowNames[kNumCurves] = {"2D", "AOS", "BEV", "3D"};
  std::string out;
  for (const ClassEvaluation& ce : result.classes) {
    const bool any = ce.curves[0].evaluated || ce.curves[2].evaluated || ce.curves[3].evaluated;
    out += ce.spec.name + Format("  (min overlap 2D %.2f, BEV %.2f, 3D %.2f)", ce.spec.min_overlap[0],
                                 ce.spec.min_overlap[1], ce.spec.min_overlap[2]);
    out += "  valid GT " + std::to_string(ce.num_gt[0]) + "/" + std::to_string(ce.num_gt[1]) + "/" +
           std::to_string(ce.num_gt[2]) + ", " + std::to_string(ce.num_det) + " detections\n";
    if (!any) {
      out += "  not evaluated: no detections of this class\n\n";
      continue;
    }
    out += "       AP_R40 Easy  Moderate      Hard  |  AP_R11 Easy  Moderate      Hard\n";
    for (int k = 0; k < kNumCurves; ++k) {
      const MetricCurves& curve = ce.curves[k];
      char name[8];
      std::snprintf(name, sizeof(name), "%-5s", kRowNames[k]);
      out += name;
      if (!curve.evaluated) {
        out += "             -         -         -  |            -         -         -\n";
        continue;
      }
      const auto& r40 = curve.ap_r40;
      const auto& r11 = curve.ap_r11;
      out += Format("  %11.4f %9.4f %9.4f", r40[0], r40[1], r40[2]) + "  |" +
             Format("  %11.4f %9.4f %9.4f", r11[0], r11[1], r11[2]) + "\n";
    }
    out += "\n";
  }
  out += std::to_string(result.num_frames) + " frames, " + std::to_string(result.num_det) +
         " detections" + (result.aos_computed ? "" : "; AOS off (a detection has alpha = -10)") +
         "\n";
  return out;
}

std::string EvalResultToJson(const EvalResult& result) {
  using nlohmann::json;
  json classes = json::object();
  for (const ClassEvaluation& ce : result.classes) {
    json c;
    c["min_overlap"] = {{"2d", ce.spec.min_overlap[0]},
                        {"bev", ce.spec.min_overlap[1]},
                        {"3d", ce.spec.min_overlap[2]}};
    c["num_gt"] = ce.num_gt;
    c["num_det"] = ce.num_det;
    for (int k = 0; k < kNumCurves; ++k) {
      const MetricCurves& curve = ce.curves[k];
      const char* name = CurveName(static_cast<EvalCurve>(k));
      if (!curve.evaluated) {
        c[name] = nullptr;
        continue;
      }
      c[name] = {{"R40", curve.ap_r40}, {"R11", curve.ap_r11}, {"precision", curve.precision}};
    }
    classes[ce.spec.name] = std::move(c);
  }
  json doc = {{"schema", "monolss.eval/1"},
              {"num_frames", result.num_frames},
              {"num_detections", result.num_det},
              {"aos_computed", result.aos_computed},
              {"recall_points", kNumRecallPoints},
              {"results", std::move(classes)}};
  return doc.dump(2) + "\n";
}

void WriteEvalJson(const EvalResult& result, const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  if (!parent.empty()) EnsureDirectory(parent);
  WriteFileAtomically(path, EvalResultToJson(result));
}

std::string DevkitStatsName(const std::string& class_name, EvalCurve curve) {
  static const char* kSuffix[kNumCurves] = {"detection", "orientation", "detection_ground",
                                            "detection_3d"};
  return "stats_" + Lowercase(class_name) + "_" + kSuffix[static_cast<int>(curve)];
}

void WriteDevkitStats(const EvalResult& result, const std::string& dir) {
  EnsureDirectory(dir);
  for (const ClassEvaluation& ce : result.classes) {
    for (int k = 0; k < kNumCurves; ++k) {
      const MetricCurves& curve = ce.curves[k];
      if (!curve.evaluated) continue;
      std::string text;
      char buffer[64];
      for (const auto& row : curve.precision) {
        for (double v : row) {
          std::snprintf(buffer, sizeof(buffer), "%f ", v);
          text += buffer;
        }
        text += "\n";
      }
      WriteFileAtomically(dir + "/" + DevkitStatsName(ce.spec.name, static_cast<EvalCurve>(k)) +
                              ".txt",
                          text);
    }
  }
}

}  // namespace monolss::eval
