#include "nn/train_config.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/error.h"

namespace monolss::nn {
namespace {

using Setter = std::function<void(const YAML::Node&, TrainConfig*)>;

template <typename T>
Setter Field(T TrainConfig::*member) {
  return [member](const YAML::Node& n, TrainConfig* c) { c->*member = n.as<T>(); };
}
template <typename T>
Setter LrField(T LrSchedule::*member) {
  return [member](const YAML::Node& n, TrainConfig* c) { c->lr.*member = n.as<T>(); };
}

const std::map<std::string, Setter>& Setters() {
  static const std::map<std::string, Setter> kSetters = {
      {"dataset.batch_size", Field(&TrainConfig::batch_size)},
      {"dataset.num_workers", Field(&TrainConfig::num_workers)},
      {"dataset.class_merging", Field(&TrainConfig::class_merging)},
      {"dataset.random_flip", Field(&TrainConfig::random_flip)},
      {"dataset.random_crop", Field(&TrainConfig::random_crop)},
      {"dataset.scale", Field(&TrainConfig::scale)},
      {"dataset.shift", Field(&TrainConfig::shift)},
      {"dataset.mixup", Field(&TrainConfig::mixup)},
      {"dataset.flip_camera", Field(&TrainConfig::flip_camera)},
      {"dataset.mixup_beta_alpha", Field(&TrainConfig::mixup_beta_alpha)},
      {"dataset.eval_cls", Field(&TrainConfig::eval_classes)},
      {"model.input_width", Field(&TrainConfig::input_width)},
      {"model.input_height", Field(&TrainConfig::input_height)},
      {"optimizer.lr", LrField(&LrSchedule::lr)},
      {"optimizer.weight_decay", Field(&TrainConfig::weight_decay)},
      {"optimizer.eps", Field(&TrainConfig::adam_eps)},
      {"lr_scheduler.warmup", LrField(&LrSchedule::warmup)},
      {"lr_scheduler.warmup_epochs", LrField(&LrSchedule::warmup_epochs)},
      {"lr_scheduler.warmup_init_lr", LrField(&LrSchedule::warmup_init_lr)},
      {"lr_scheduler.decay_rate", LrField(&LrSchedule::decay_rate)},
      {"lr_scheduler.decay_list", LrField(&LrSchedule::decay_list)},
      {"trainer.max_epoch", Field(&TrainConfig::max_epoch)},
      {"trainer.eval_start", Field(&TrainConfig::eval_start)},
      {"trainer.eval_frequency", Field(&TrainConfig::eval_frequency)},
      {"trainer.save_frequency", Field(&TrainConfig::save_frequency)},
      {"trainer.disp_frequency", Field(&TrainConfig::disp_frequency)},
      {"trainer.accumulate", Field(&TrainConfig::accumulate)},
      {"trainer.seed", Field(&TrainConfig::seed)},
      {"trainer.threads", Field(&TrainConfig::threads)},
      {"trainer.e0_pass", Field(&TrainConfig::e0_pass)},
      {"trainer.freeze_bn", Field(&TrainConfig::freeze_bn)},
      {"lss.enabled", Field(&TrainConfig::lss)},
      {"lss.start_epoch", Field(&TrainConfig::lss_start_epoch)},
      {"lss.variant", Field(&TrainConfig::lss_variant)},
      {"lss.ratio_threshold", Field(&TrainConfig::lss_ratio_threshold)},
      {"lss.tau", Field(&TrainConfig::lss_tau)},
      {"htl.enabled", Field(&TrainConfig::htl)},
      {"htl.stat_epochs", Field(&TrainConfig::htl_stat_epochs)},
      {"htl.total_epochs", Field(&TrainConfig::htl_total_epochs)},
      {"tester.threshold", Field(&TrainConfig::threshold)},
  };
  return kSetters;
}

// Keys of the official kitti.yaml that do not apply here (paths, loader and logging settings).
bool IgnoredOfficialKey(const std::string& key) {
  static const char* kKeys[] = {"dataset.type", "dataset.data_dir", "dataset.root_dir", "dataset.label_dir",
                                "dataset.use_dontcare", "dataset.use_3d_center", "dataset.writelist",
                                "dataset.drop_last_val", "model.type", "model.backbone", "model.neck",
                                "optimizer.type", "trainer.log_dir", "trainer.out_dir",
                                "trainer.resume_model", "tester.out_dir", "tester.resume_model"};
  for (const char* k : kKeys) {
    if (key == k) return true;
  }
  return false;
}

void Set(const std::string& key, const YAML::Node& value, TrainConfig* c, const std::string& source) {
  const auto it = Setters().find(key);
  if (it == Setters().end()) {
    if (IgnoredOfficialKey(key)) return;
    throw Error(source + ": unknown setting '" + key + "'");
  }
  try {
    it->second(value, c);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": setting '" + key + "': cannot read the value (" + e.msg + ")");
  }
}

}  // namespace

AugmentOptions TrainConfig::Augmentation() const {
  AugmentOptions a;
  a.flip = random_flip;
  a.crop = random_crop;
  a.mixup = mixup;
  a.scale = scale;
  a.shift = shift;
  a.flip_camera = flip_camera;
  a.beta_alpha = mixup_beta_alpha;
  return a;
}

int TrainConfig::LssStartEpoch() const {
  return lss_start_epoch >= 0 ? lss_start_epoch : static_cast<int>(std::lround(0.3 * max_epoch));
}

std::string TrainConfig::Validate() const {
  if (batch_size < 1) return "dataset.batch_size must be >= 1";
  if (num_workers < 1) return "dataset.num_workers must be >= 1";
  for (double p : {random_flip, random_crop, mixup}) {
    if (!(p >= 0 && p <= 1)) return "augmentation probabilities must be in [0, 1]";
  }
  if (const std::string a = Augmentation().Validate(); !a.empty()) return "dataset: " + a;
  if (input_width <= 0 || input_height <= 0 || input_width % 32 || input_height % 32) {
    return "model.input_width and input_height must be positive multiples of 32";
  }
  if (!(lr.lr > 0) || !(weight_decay >= 0) || !(adam_eps > 0)) {
    return "optimizer.lr and eps must be > 0, weight_decay >= 0";
  }
  if (lr.warmup && (lr.warmup_epochs < 1 || !(lr.warmup_init_lr > 0))) return "invalid warm-up";
  if (max_epoch < 1) return "trainer.max_epoch must be >= 1";
  if (eval_frequency < 1 || save_frequency < 1 || disp_frequency < 1) return "frequencies must be >= 1";
  if (accumulate < 1) return "trainer.accumulate must be >= 1";
  if (threads < 0) return "trainer.threads must be >= 0";
  if (lss_variant != "official" && lss_variant != "paper") return "lss.variant must be official or paper";
  if (!(lss_tau > 0) || !(lss_ratio_threshold >= 1)) return "lss.tau must be > 0, ratio_threshold >= 1";
  if (htl_stat_epochs < 3 || htl_total_epochs <= 5) return "htl.stat_epochs >= 3 and total_epochs > 5";
  if (!(threshold >= 0 && threshold <= 1)) return "tester.threshold must be in [0, 1]";
  return "";
}

std::string TrainConfig::ToYaml() const {
  YAML::Emitter out;
  const auto list = [&](const auto& v) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& x : v) out << x;
    out << YAML::EndSeq;
  };
  out << YAML::BeginMap;
  out << YAML::Key << "dataset" << YAML::Value << YAML::BeginMap << YAML::Key << "batch_size" << YAML::Value
      << batch_size << YAML::Key << "num_workers" << YAML::Value << num_workers << YAML::Key
      << "class_merging" << YAML::Value << class_merging << YAML::Key << "random_flip" << YAML::Value
      << random_flip << YAML::Key << "random_crop" << YAML::Value << random_crop << YAML::Key << "scale"
      << YAML::Value << scale << YAML::Key << "shift" << YAML::Value << shift << YAML::Key << "mixup"
      << YAML::Value << mixup << YAML::Key << "flip_camera" << YAML::Value << flip_camera << YAML::Key
      << "mixup_beta_alpha" << YAML::Value << mixup_beta_alpha << YAML::Key << "eval_cls" << YAML::Value;
  list(eval_classes);
  out << YAML::EndMap;
  out << YAML::Key << "model" << YAML::Value << YAML::BeginMap << YAML::Key << "input_width" << YAML::Value
      << input_width << YAML::Key << "input_height" << YAML::Value << input_height << YAML::EndMap;
  out << YAML::Key << "optimizer" << YAML::Value << YAML::BeginMap << YAML::Key << "lr" << YAML::Value << lr.lr
      << YAML::Key << "weight_decay" << YAML::Value << weight_decay << YAML::Key << "eps" << YAML::Value << adam_eps
      << YAML::EndMap;
  out << YAML::Key << "lr_scheduler" << YAML::Value << YAML::BeginMap << YAML::Key << "warmup" << YAML::Value
      << lr.warmup << YAML::Key << "warmup_epochs" << YAML::Value << lr.warmup_epochs << YAML::Key
      << "warmup_init_lr" << YAML::Value << lr.warmup_init_lr << YAML::Key << "decay_rate" << YAML::Value
      << lr.decay_rate << YAML::Key << "decay_list" << YAML::Value;
  list(lr.decay_list);
  out << YAML::EndMap;
  out << YAML::Key << "trainer" << YAML::Value << YAML::BeginMap << YAML::Key << "max_epoch" << YAML::Value
      << max_epoch << YAML::Key << "eval_start" << YAML::Value << eval_start << YAML::Key << "eval_frequency"
      << YAML::Value << eval_frequency << YAML::Key << "save_frequency" << YAML::Value << save_frequency
      << YAML::Key << "disp_frequency" << YAML::Value << disp_frequency << YAML::Key << "accumulate"
      << YAML::Value << accumulate << YAML::Key << "seed" << YAML::Value << seed << YAML::Key << "threads"
      << YAML::Value << threads << YAML::Key << "e0_pass" << YAML::Value << e0_pass << YAML::Key << "freeze_bn" << YAML::Value
      << freeze_bn << YAML::EndMap;
  out << YAML::Key << "lss" << YAML::Value << YAML::BeginMap << YAML::Key << "enabled" << YAML::Value << lss
      << YAML::Key << "start_epoch" << YAML::Value << lss_start_epoch << YAML::Key << "variant" << YAML::Value
      << lss_variant << YAML::Key << "ratio_threshold" << YAML::Value << lss_ratio_threshold << YAML::Key
      << "tau" << YAML::Value << lss_tau << YAML::EndMap;
  out << YAML::Key << "htl" << YAML::Value << YAML::BeginMap << YAML::Key << "enabled" << YAML::Value << htl
      << YAML::Key << "stat_epochs" << YAML::Value << htl_stat_epochs << YAML::Key << "total_epochs"
      << YAML::Value << htl_total_epochs << YAML::EndMap;
  out << YAML::Key << "tester" << YAML::Value << YAML::BeginMap << YAML::Key << "threshold" << YAML::Value
      << threshold << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

TrainConfig ParseTrainConfig(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  TrainConfig c;
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw Error(source + ": expected sections (dataset, trainer, ...)");
  try {
    for (const auto& section : root) {
      const std::string name = section.first.as<std::string>();
      if (!section.second.IsMap()) throw Error(source + ": section '" + name + "' must hold key: value pairs");
      for (const auto& kv : section.second) Set(name + "." + kv.first.as<std::string>(), kv.second, &c, source);
    }
  } catch (const YAML::Exception& e) {  // e.g. a key that is not a string
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return c;
}

TrainConfig LoadTrainConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseTrainConfig(ss.str(), path);
}

void ApplyOverride(const std::string& assignment, TrainConfig* c) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw Error("--set " + assignment + ": expected section.key=value");
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw Error("--set " + assignment + ": cannot read the value");
  }
  if (IgnoredOfficialKey(key)) throw Error("--set " + assignment + ": '" + key + "' does not apply here");
  Set(key, value, c, "--set " + assignment);
}

}  // namespace monolss::nn
