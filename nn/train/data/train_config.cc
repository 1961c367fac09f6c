#include "monolss/nn/train/data/train_config.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <algorithm>
#include <vector>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"
#include "monolss/core/yaml_keys.h"

namespace monolss::train {
namespace {

// One setting: its "section.key" name, how to read it and how to write it. The table below is
// the one list of settings: parsing, overrides and ToYaml all use it, in this order.
struct Setting {
  std::string key;
  std::function<void(const YAML::Node&, TrainConfig*)> set;
  std::function<YAML::Node(const TrainConfig&)> get;
};

template <typename T>
Setting Field(const char* key, T TrainConfig::*member) {
  return {key, [member](const YAML::Node& n, TrainConfig* c) { c->*member = n.as<T>(); },
          [member](const TrainConfig& c) { return YAML::Node(c.*member); }};
}
template <typename T>
Setting LrField(const char* key, T LrSchedule::*member) {
  return {key, [member](const YAML::Node& n, TrainConfig* c) { c->lr.*member = n.as<T>(); },
          [member](const TrainConfig& c) { return YAML::Node(c.lr.*member); }};
}

const std::vector<Setting>& Settings() {
  static const std::vector<Setting> kSettings = {
      Field("dataset.batch_size", &TrainConfig::batch_size),
      Field("dataset.num_workers", &TrainConfig::num_workers),
      Field("dataset.class_merging", &TrainConfig::class_merging),
      Field("dataset.random_flip", &TrainConfig::random_flip),
      Field("dataset.random_crop", &TrainConfig::random_crop),
      Field("dataset.scale", &TrainConfig::scale),
      Field("dataset.shift", &TrainConfig::shift),
      Field("dataset.mixup", &TrainConfig::mixup),
      Field("dataset.flip_camera", &TrainConfig::flip_camera),
      Field("dataset.mixup_beta_alpha", &TrainConfig::mixup_beta_alpha),
      Field("dataset.eval_cls", &TrainConfig::eval_classes),
      Field("model.input_width", &TrainConfig::input_width),
      Field("model.input_height", &TrainConfig::input_height),
      LrField("optimizer.lr", &LrSchedule::lr),
      Field("optimizer.weight_decay", &TrainConfig::weight_decay),
      Field("optimizer.eps", &TrainConfig::adam_eps),
      LrField("lr_scheduler.warmup", &LrSchedule::warmup),
      LrField("lr_scheduler.warmup_epochs", &LrSchedule::warmup_epochs),
      LrField("lr_scheduler.warmup_init_lr", &LrSchedule::warmup_init_lr),
      LrField("lr_scheduler.decay_rate", &LrSchedule::decay_rate),
      LrField("lr_scheduler.decay_list", &LrSchedule::decay_list),
      Field("trainer.max_epoch", &TrainConfig::max_epoch),
      Field("trainer.eval_start", &TrainConfig::eval_start),
      Field("trainer.eval_frequency", &TrainConfig::eval_frequency),
      Field("trainer.save_frequency", &TrainConfig::save_frequency),
      Field("trainer.disp_frequency", &TrainConfig::disp_frequency),
      Field("trainer.accumulate", &TrainConfig::accumulate),
      Field("trainer.seed", &TrainConfig::seed),
      Field("trainer.threads", &TrainConfig::threads),
      Field("trainer.e0_pass", &TrainConfig::e0_pass),
      Field("trainer.freeze_bn", &TrainConfig::freeze_bn),
      Field("lss.enabled", &TrainConfig::lss),
      Field("lss.start_epoch", &TrainConfig::lss_start_epoch),
      Field("lss.variant", &TrainConfig::lss_variant),
      Field("lss.ratio_threshold", &TrainConfig::lss_ratio_threshold),
      Field("lss.tau", &TrainConfig::lss_tau),
      Field("htl.enabled", &TrainConfig::htl),
      Field("htl.stat_epochs", &TrainConfig::htl_stat_epochs),
      Field("htl.total_epochs", &TrainConfig::htl_total_epochs),
      Field("tester.threshold", &TrainConfig::threshold),
  };
  return kSettings;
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
  const auto it = std::find_if(Settings().begin(), Settings().end(), [&](const Setting& s) { return s.key == key; });
  if (it == Settings().end()) {
    if (IgnoredOfficialKey(key)) return;
    throw Error(source + ": unknown setting '" + key + "'");
  }
  try {
    it->set(value, c);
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
  YAML::Node root;
  for (const Setting& setting : Settings()) {
    const size_t dot = setting.key.find('.');
    YAML::Node value = setting.get(*this);
    if (value.IsSequence()) value.SetStyle(YAML::EmitterStyle::Flow);
    root[setting.key.substr(0, dot)][setting.key.substr(dot + 1)] = value;
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

TrainConfig ParseTrainConfig(const std::string& text, const std::string& source) {
  CheckYamlKeysUnique(text, source);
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
  return ParseTrainConfig(ReadTextFile(path, size_t{1} << 20), path);  // a config is ~2 kB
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

}  // namespace monolss::train
