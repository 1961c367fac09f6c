#include "monolss/nn/train/trainer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "monolss/core/image_io.h"
#include "monolss/core/atomic_file.h"
#include "monolss/core/calibration.h"
#include "monolss/core/error.h"
#include "monolss/core/eval/evaluation.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/line_plot.h"
#include "monolss/core/progress.h"
#include "monolss/nn/train/data/batch_loader.h"
#include "monolss/nn/train/internal/detect_net.h"
#include "monolss/nn/train/internal/distributed.h"
#include "monolss/nn/train/internal/losses.h"
#include "monolss/nn/train/internal/official_init.h"
#include "monolss/nn/train/internal/state_dict.h"
#include "monolss/nn/train/data/target_drawing.h"
#include "monolss/nn/train/internal/train_batch.h"
#include "monolss/nn/train/internal/train_checkpoint.h"

namespace monolss::train {
namespace {

namespace fs = std::filesystem;
using train::TermValues;

// Appends lines to a log file (a header first when the file is new).
class LogFile {
 public:
  LogFile(const std::string& path, const std::string& header) : path_(path) {
    const bool fresh = !fs::exists(path);
    file_ = std::fopen(path.c_str(), "a");
    if (!file_) throw Error(path + ": cannot open the log for writing");
    if (fresh && !header.empty()) Write(header);
  }
  ~LogFile() { std::fclose(file_); }
  void Write(const std::string& line) {
    std::fputs((line + "\n").c_str(), file_);
    std::fflush(file_);
  }

 private:
  std::string path_;
  std::FILE* file_;
};

TermValues ToValues(const train::LossTerms& l) {
  TermValues v{};
  for (int k = 0; k < train::kNumLossTerms; ++k) v[k] = l.terms[k].item<double>();
  return v;
}

std::string TermsCsv(const TermValues& t) {
  std::string s;
  for (double v : t) s += fmt::format(",{:.6g}", v);
  return s;
}

nlohmann::json TermsJson(const TermValues& t) {
  nlohmann::json j;
  for (int k = 0; k < train::kNumLossTerms; ++k) j[train::LossTermName(static_cast<train::LossTerm>(k))] = t[k];
  return j;
}

std::string TermHeader(const std::string& prefix) {
  std::string s;
  for (int k = 0; k < train::kNumLossTerms; ++k) s += "," + prefix + train::LossTermName(static_cast<train::LossTerm>(k));
  return s;
}

struct EvalRow {
  int epoch = 0;
  std::vector<std::array<double, 3>> ap_3d, ap_bev, ap_2d;  // per eval class: Easy, Moderate, Hard
};

// The in-process evaluation of the network on the validation frames (leaves it in eval mode).
EvalRow EvaluateOnSplit(train::MonoLssNetImpl& net, const train::TrainConfig& c, const KittiRoot& root,
                        const std::vector<std::string>& ids, int epoch, bool quiet) {
  net.eval();
  detect::DetectorOptions options;
  options.weights_path = "(in memory)";
  options.score_threshold = c.threshold;
  options.input_width = c.input_width;
  options.input_height = c.input_height;
  std::vector<eval::EvalFrame> frames(ids.size());
  std::unique_ptr<Progress> progress = quiet ? nullptr : std::make_unique<Progress>("evaluating", ids.size());
  const int chunk = 4;
  for (size_t begin = 0; begin < ids.size(); begin += chunk) {
    const size_t end = std::min(ids.size(), begin + chunk);
    std::vector<cv::Mat> images;
    std::vector<Calibration> calibs;
    for (size_t i = begin; i < end; ++i) {
      images.push_back(ReadImage(root.ImagePath(ids[i])));
      calibs.push_back(ReadCalibrationFile(root.CalibPath(ids[i])));
    }
    const auto detections = train::DetectWithNetwork(net, options, images, calibs);
    for (size_t i = begin; i < end; ++i) {
      eval::EvalFrame& f = frames[i];
      f.id = ids[i];
      f.gt = ReadLabelFile(root.LabelPath(ids[i]));
      for (const Detection& d : detections[i - begin]) f.det.push_back(AsWritten(d.object));
    }
    if (progress) progress->Advance(static_cast<int>(end - begin));
  }
  if (progress) progress->Finish();
  eval::EvalOptions eval_options;
  eval_options.classes.clear();
  for (const std::string& name : c.eval_classes) eval_options.classes.push_back(eval::MakeEvalClass(name));
  const eval::EvalResult result = eval::Evaluate(frames, eval_options);
  EvalRow row;
  row.epoch = epoch;
  for (const eval::ClassEvaluation& ce : result.classes) {
    row.ap_3d.push_back(ce.curves[static_cast<int>(eval::EvalCurve::k3D)].ap_r40);
    row.ap_bev.push_back(ce.curves[static_cast<int>(eval::EvalCurve::kBev)].ap_r40);
    row.ap_2d.push_back(ce.curves[static_cast<int>(eval::EvalCurve::kImage)].ap_r40);
  }
  return row;
}

void WriteCurves(const std::string& out, const std::vector<std::pair<int, TermValues>>& losses,
                 const std::vector<EvalRow>& evals, const train::TrainConfig& c) {
  std::vector<PlotSeries> loss_series(train::kNumLossTerms);
  for (int k = 0; k < train::kNumLossTerms; ++k) {
    loss_series[k].name = train::LossTermName(static_cast<train::LossTerm>(k));
    for (const auto& [epoch, t] : losses) {
      loss_series[k].x.push_back(epoch + 1);
      loss_series[k].y.push_back(t[k]);
    }
  }
  WriteLinePlot(out + "/loss_curves.png", "Training losses (epoch means, unweighted)", "epoch", loss_series, true);
  if (evals.empty()) return;
  std::vector<PlotSeries> ap;
  for (size_t ci = 0; ci < c.eval_classes.size(); ++ci) {
    for (const char* metric : {"3D", "BEV", "2D"}) {
      PlotSeries s;
      s.name = c.eval_classes[ci] + " " + metric + " Mod";
      for (const EvalRow& r : evals) {
        const auto& v = std::string(metric) == "3D" ? r.ap_3d : std::string(metric) == "BEV" ? r.ap_bev : r.ap_2d;
        s.x.push_back(r.epoch);
        s.y.push_back(v[ci][1]);
      }
      ap.push_back(s);
    }
  }
  WriteLinePlot(out + "/ap_curves.png", "Validation AP R40 (Moderate)", "epoch", ap, false);
}

}  // namespace

namespace {

// BatchNorm in train mode, or (trainer.freeze_bn) with its running statistics.
void SetTrainMode(train::MonoLssNetImpl& net, bool freeze_bn) {
  net.train();
  if (!freeze_bn) return;
  for (const auto& m : net.modules()) {
    if (dynamic_cast<torch::nn::BatchNorm2dImpl*>(m.get())) m->eval();
  }
}

// The per-epoch outputs, written by rank 0 only.
struct RunLogs {
  explicit RunLogs(const std::string& out)
      : csv(out + "/train_log.csv", "epoch,lr,seconds,images_per_second" + TermHeader("") + TermHeader("w_")),
        jsonl(out + "/train_log.jsonl", ""),
        eval_csv(out + "/eval_log.csv", "epoch,class,3d_easy,3d_mod,3d_hard,bev_easy,bev_mod,bev_hard,2d_easy,2d_mod,2d_hard"),
        eval_jsonl(out + "/eval_log.jsonl", "") {}
  void Epoch(int epoch, double lr, double seconds, double images_per_second, bool lss, const TermValues& mean,
             const TermValues& weights) {
    csv.Write(fmt::format("{},{:.6g},{:.2f},{:.3f}", epoch, lr, seconds, images_per_second) + TermsCsv(mean) +
              TermsCsv(weights));
    jsonl.Write(nlohmann::json{{"epoch", epoch}, {"lr", lr}, {"seconds", seconds}, {"lss", lss},
                               {"loss", TermsJson(mean)}, {"weights", TermsJson(weights)}}
                    .dump());
  }
  void Eval(const EvalRow& row, const std::vector<std::string>& classes) {
    for (size_t ci = 0; ci < classes.size(); ++ci) {
      const auto &a = row.ap_3d[ci], &bev = row.ap_bev[ci], &d2 = row.ap_2d[ci];
      eval_csv.Write(fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}", row.epoch,
                                 classes[ci], a[0], a[1], a[2], bev[0], bev[1], bev[2], d2[0], d2[1], d2[2]));
      eval_jsonl.Write(nlohmann::json{{"epoch", row.epoch}, {"class", classes[ci]}, {"ap_r40_3d", a},
                                      {"ap_r40_bev", bev}, {"ap_r40_2d", d2}}
                           .dump());
    }
  }
  LogFile csv, jsonl, eval_csv, eval_jsonl;
};

torch::Tensor ToTensor(const TermValues& v) { return torch::tensor(std::vector<double>(v.begin(), v.end()), torch::kFloat64); }
TermValues FromTensor(const torch::Tensor& t) {
  TermValues v{};
  for (int k = 0; k < train::kNumLossTerms; ++k) v[k] = t[k].item<double>();
  return v;
}

void ThrowIfNotFinite(const train::LossTerms& terms, const torch::Tensor& total, int epoch, int batch) {
  if (std::isfinite(total.item<double>())) return;
  std::string values;
  for (int k = 0; k < train::kNumLossTerms; ++k) {
    values += fmt::format(" {}={:.4g}", train::LossTermName(static_cast<train::LossTerm>(k)), terms.terms[k].item<double>());
  }
  throw Error(fmt::format("epoch {} batch {}: the loss is not finite (weighted total {}):{}", epoch, batch,
                          total.item<double>(), values));
}

std::unique_ptr<Progress> MaybeProgress(bool show, const std::string& label, int total) {
  return show ? std::make_unique<Progress>(label, total) : nullptr;
}

}  // namespace

namespace {

// The frames of a split, checked before anything is trained.
std::vector<std::string> SplitIds(const KittiRoot& root, const std::string& split) {
  const std::vector<std::string> ids = root.ReadSplit(split);
  if (ids.empty()) throw Error(root.SplitPath(split) + ": the split is empty");
  return ids;
}

train::FrameGeometry GeometryOf(const train::TrainConfig& c) {
  train::FrameGeometry geometry;
  geometry.input_width = c.input_width;
  geometry.input_height = c.input_height;
  geometry.targets.out_width = c.input_width / 4;
  geometry.targets.out_height = c.input_height / 4;
  geometry.targets.class_merging = c.class_merging;
  return geometry;
}

// Train's dump mode: the first batch of epoch 1 as augmented, with its targets drawn.
void DumpFirstBatch(train::BatchLoader& loader, const train::TrainConfig& c, const std::string& dir) {
  fs::create_directories(dir);
  loader.StartEpoch(static_cast<uint64_t>(c.seed) * 7919ULL, true, 0);
  const std::vector<train::TrainFrame> frames = loader.Next();
  for (size_t i = 0; i < frames.size(); ++i) {
    WriteImage(fmt::format("{}/{:02d}_{}.png", dir, i, frames[i].id), train::DrawTrainFrame(frames[i]));
  }
}

// One training run: the network, its optimizer and state, the logs; each step a method.
class Training {
 public:
  Training(const train::TrainConfig& c, const TrainRun& run, const KittiRoot& root, std::vector<std::string> train_ids,
           std::vector<std::string> val_ids, train::Distributed* dist, train::BatchLoader* loader)
      : c_(c), run_(run), root_(root), train_ids_(std::move(train_ids)), val_ids_(std::move(val_ids)), dist_(dist),
        loader_(loader), main_(dist->is_main()), show_(main_ && !run.quiet) {
    torch::manual_seed(c.seed);  // before the network is built: its construction draws from it too
    net_ = train::MonoLssNet();
    train::InitializeLikeOfficial(*net_);
    if (!run.init_weights.empty()) train::LoadStateDict(*net_, torchio::ReadTorchFile(run.init_weights), run.init_weights);
    optimizer_ = train::MakeOfficialAdam(*net_, c.lr.lr, c.weight_decay, c.adam_eps);
    state_.htl = train::HierarchicalTaskLearning(c.htl_stat_epochs, c.htl_total_epochs);
    if (!run.resume.empty()) train::LoadTrainCheckpoint(run.resume, *net_, optimizer_.get(), &state_);
    state_.config_yaml = c.ToYaml();
    dist->BroadcastFromMain(*net_);
    SetTrainMode(*net_, c.freeze_bn);
    if (main_) {
      fs::create_directories(run.out_dir + "/checkpoints");
      WriteFileAtomically(run.out_dir + "/config.yaml", c.ToYaml());
      logs_ = std::make_unique<RunLogs>(run.out_dir);
    }
    loss_options_.lss_options.variant = c.lss_variant == "paper" ? train::LssVariant::kPaper : train::LssVariant::kOfficial;
    loss_options_.lss_options.tau = c.lss_tau;
    loss_options_.lss_options.ratio_threshold = c.lss_ratio_threshold;
  }

  TrainSummary Run() {
    if (run_.resume.empty() && c_.htl && c_.e0_pass) LossStatisticsPass();
    for (int epoch = static_cast<int>(state_.epoch); epoch < c_.max_epoch; ++epoch) {
      if (!RunEpoch(epoch)) return Finish();  // stopped mid-epoch: checkpointed
      AfterEpoch(epoch);
      if (dist_->Any(Stopping()) && epoch + 1 != c_.max_epoch) {
        Save(run_.out_dir + "/checkpoints/interrupted.pth");
        summary_.interrupted = true;
        break;
      }
    }
    return Finish();
  }

 private:
  bool Stopping() const { return run_.stop && run_.stop->load(); }

  void Save(const std::string& path) {
    state_.rng_state = torch::globalContext().defaultGenerator(torch::kCPU).get_state();
    if (main_) train::SaveTrainCheckpoint(path, *net_, *optimizer_, state_);
    summary_.last_checkpoint = path;
  }

  TrainSummary Finish() {
    summary_.images_per_second = step_images_ / std::max(step_seconds_, 1e-9);
    return summary_;
  }

  // The official pre-training pass: epoch-0 loss statistics for HTL (no gradients, train mode,
  // so BatchNorm statistics move as in the official code).
  void LossStatisticsPass() {
    torch::NoGradGuard no_grad;
    loader_->StartEpoch(static_cast<uint64_t>(c_.seed) * 7919ULL + 1000003ULL, true, 0);
    std::unique_ptr<Progress> progress = MaybeProgress(show_, "loss statistics", loader_->NumBatches());
    TermValues sums{};
    for (int b = 0; b < loader_->NumBatches(); ++b) {
      const std::vector<train::TrainFrame> frames = loader_->Next();
      if (!frames.empty()) {
        const train::TrainBatch batch = train::Collate(frames);
        const TermValues v = ToValues(train::ComputeLosses(train::ForwardTrain(*net_, batch), batch, loss_options_));
        for (int k = 0; k < train::kNumLossTerms; ++k) sums[k] += v[k];
      }
      if (progress) progress->Advance();
    }
    if (progress) progress->Finish();
    const torch::Tensor t = ToTensor(sums);
    dist_->AverageInPlace({t});
    state_.last_epoch_loss = FromTensor(t / loader_->NumBatches());
  }

  // The epoch's loss weights, learning rate, LSS switch and random streams (or, resuming
  // mid-epoch, the stream where the checkpoint left it).
  void StartEpoch(int epoch) {
    if (state_.batch_in_epoch == 0) {
      state_.weights = c_.htl ? state_.htl.ComputeWeights(state_.last_epoch_loss, epoch) : TermValues{1, 1, 1, 1, 1, 1, 1};
      state_.partial_sums = {};
      // The LSS Gumbel noise: a stream per epoch and rank.
      torch::manual_seed(static_cast<uint64_t>(c_.seed) * 1000003ULL + epoch + 7777ULL * dist_->rank());
    } else if (state_.rng_state.defined()) {
      at::Generator generator = torch::globalContext().defaultGenerator(torch::kCPU);
      generator.set_state(state_.rng_state);
    }
    lr_ = c_.lr.At(epoch);
    for (auto& group : optimizer_->param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr_);
    loss_options_.lss = c_.lss && epoch >= c_.LssStartEpoch();
    loader_->StartEpoch(static_cast<uint64_t>(c_.seed) * 7919ULL + epoch, true, static_cast<int>(state_.batch_in_epoch));
  }

  // One batch: forward, losses, backward; a step every `accumulate` batches.
  void TrainBatch(int epoch, int b, int batches, TermValues* sums) {
    const std::vector<train::TrainFrame> frames = loader_->Next();
    const auto t0 = std::chrono::steady_clock::now();
    if (!frames.empty()) {  // the last global batch may leave a rank without frames
      const train::TrainBatch batch = train::Collate(frames);
      const train::LossTerms terms = train::ComputeLosses(train::ForwardTrain(*net_, batch), batch, loss_options_);
      const torch::Tensor total = terms.Weighted(state_.weights);
      ThrowIfNotFinite(terms, total, epoch + 1, b + 1);
      (total / c_.accumulate).backward();
      const TermValues v = ToValues(terms);
      for (int k = 0; k < train::kNumLossTerms; ++k) (*sums)[k] += v[k];
    }
    if ((b + 1) % c_.accumulate == 0 || b + 1 == batches) {
      dist_->AverageGradients(*net_);
      optimizer_->step();
      optimizer_->zero_grad();
    }
    step_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    step_images_ += static_cast<int64_t>(frames.size());
  }

  // False when stopped mid-epoch (the partial sums checkpointed for an exact resume).
  bool RunEpoch(int epoch) {
    const bool mid_epoch = state_.batch_in_epoch > 0;
    StartEpoch(epoch);
    const int batches = loader_->NumBatches();
    std::unique_ptr<Progress> progress = MaybeProgress(show_, fmt::format("epoch {}/{}", epoch + 1, c_.max_epoch), batches);
    if (progress && mid_epoch) progress->Advance(static_cast<int>(state_.batch_in_epoch));
    const auto epoch_start = std::chrono::steady_clock::now();
    optimizer_->zero_grad();
    TermValues sums = state_.partial_sums;
    for (int b = static_cast<int>(state_.batch_in_epoch); b < batches; ++b) {
      TrainBatch(epoch, b, batches, &sums);
      state_.batch_in_epoch = b + 1;
      if (progress) progress->Advance();
      if (dist_->Any(Stopping()) && b + 1 < batches) {
        const torch::Tensor t = ToTensor(sums);
        dist_->AverageInPlace({t});
        state_.partial_sums = FromTensor(t);
        Save(run_.out_dir + "/checkpoints/interrupted.pth");
        summary_.interrupted = true;
        return false;
      }
    }
    if (progress) progress->Finish();
    const torch::Tensor t = ToTensor(sums);
    dist_->AverageInPlace({t});
    const TermValues mean = FromTensor(t / batches);
    state_.last_epoch_loss = mean;
    state_.epoch = epoch + 1;
    state_.batch_in_epoch = 0;
    state_.partial_sums = {};
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_start).count();
    if (logs_) logs_->Epoch(epoch + 1, lr_, seconds, train_ids_.size() / seconds, loss_options_.lss, mean, state_.weights);
    loss_history_.emplace_back(epoch, mean);
    summary_.epoch_losses.push_back(std::vector<double>(mean.begin(), mean.end()));
    ++summary_.epochs_done;
    return true;
  }

  // Evaluation, checkpoint and curves as the config asks.
  void AfterEpoch(int epoch) {
    const bool last = epoch + 1 == c_.max_epoch;
    if (main_ && !val_ids_.empty() && state_.epoch >= c_.eval_start && (state_.epoch % c_.eval_frequency == 0 || last)) {
      eval_history_.push_back(EvaluateOnSplit(*net_, c_, root_, val_ids_, epoch + 1, run_.quiet));
      SetTrainMode(*net_, c_.freeze_bn);
      logs_->Eval(eval_history_.back(), c_.eval_classes);
    }
    if (state_.epoch % c_.save_frequency == 0 || last) {
      Save(fmt::format("{}/checkpoints/checkpoint_epoch_{}.pth", run_.out_dir, state_.epoch));
    }
    if (main_) WriteCurves(run_.out_dir, loss_history_, eval_history_, c_);
  }

  const train::TrainConfig& c_;
  const TrainRun& run_;
  const KittiRoot& root_;
  const std::vector<std::string> train_ids_, val_ids_;
  train::Distributed* dist_;
  train::BatchLoader* loader_;
  const bool main_, show_;
  train::MonoLssNet net_{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer_;
  train::TrainerState state_;
  std::unique_ptr<RunLogs> logs_;
  train::LossOptions loss_options_;
  double lr_ = 0;
  std::vector<std::pair<int, TermValues>> loss_history_;
  std::vector<EvalRow> eval_history_;
  double step_seconds_ = 0;
  int64_t step_images_ = 0;
  TrainSummary summary_;
};

}  // namespace

TrainSummary Train(const train::TrainConfig& c, const TrainRun& run) {
  if (const std::string problem = c.Validate(); !problem.empty()) throw Error("train config: " + problem);
  const KittiRoot root(run.kitti_root);
  std::vector<std::string> train_ids = SplitIds(root, run.train_split);
  std::vector<std::string> val_ids = run.val_split.empty() ? std::vector<std::string>{} : root.ReadSplit(run.val_split);
  for (const std::string& name : c.eval_classes) eval::MakeEvalClass(name);  // unknown names fail now, not after an epoch
  const std::unique_ptr<train::Distributed> dist = train::Distributed::FromEnvironment();
  train::BatchLoader loader(root, train_ids, GeometryOf(c), c, dist->rank(), dist->world());
  if (!run.dump_batch_dir.empty()) {
    if (dist->is_main()) DumpFirstBatch(loader, c, run.dump_batch_dir);
    return {};
  }
  if (run.out_dir.empty()) throw Error("train: no output directory");
  return Training(c, run, root, std::move(train_ids), std::move(val_ids), dist.get(), &loader).Run();
}

}  // namespace monolss::train
