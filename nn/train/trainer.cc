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

TrainSummary Train(const train::TrainConfig& c, const TrainRun& run) {
  if (const std::string problem = c.Validate(); !problem.empty()) throw Error("train config: " + problem);
  const KittiRoot root(run.kitti_root);
  const std::vector<std::string> train_ids = root.ReadSplit(run.train_split);
  if (train_ids.empty()) throw Error(root.SplitPath(run.train_split) + ": the split is empty");
  const std::vector<std::string> val_ids = run.val_split.empty() ? std::vector<std::string>{} : root.ReadSplit(run.val_split);
  for (const std::string& name : c.eval_classes) eval::MakeEvalClass(name);  // unknown names fail now, not after an epoch
  const std::unique_ptr<train::Distributed> dist = train::Distributed::FromEnvironment();
  const bool main = dist->is_main(), show = main && !run.quiet;

  train::FrameGeometry geometry;
  geometry.input_width = c.input_width;
  geometry.input_height = c.input_height;
  geometry.targets.out_width = c.input_width / 4;
  geometry.targets.out_height = c.input_height / 4;
  geometry.targets.class_merging = c.class_merging;

  TrainSummary summary;
  train::BatchLoader loader(root, train_ids, geometry, c, dist->rank(), dist->world());
  if (!run.dump_batch_dir.empty()) {
    if (!main) return summary;
    fs::create_directories(run.dump_batch_dir);
    loader.StartEpoch(static_cast<uint64_t>(c.seed) * 7919ULL, true, 0);
    const std::vector<train::TrainFrame> frames = loader.Next();
    for (size_t i = 0; i < frames.size(); ++i) {
      const std::string path = fmt::format("{}/{:02d}_{}.png", run.dump_batch_dir, i, frames[i].id);
      WriteImage(path, train::DrawTrainFrame(frames[i]));
    }
    return summary;
  }
  if (run.out_dir.empty()) throw Error("train: no output directory");

  torch::manual_seed(c.seed);
  train::MonoLssNet net;
  train::InitializeLikeOfficial(*net);
  if (!run.init_weights.empty()) train::LoadStateDict(*net, torchio::ReadTorchFile(run.init_weights), run.init_weights);
  std::unique_ptr<torch::optim::Adam> optimizer = train::MakeOfficialAdam(*net, c.lr.lr, c.weight_decay, c.adam_eps);
  train::TrainerState state;
  state.htl = train::HierarchicalTaskLearning(c.htl_stat_epochs, c.htl_total_epochs);
  if (!run.resume.empty()) train::LoadTrainCheckpoint(run.resume, *net, optimizer.get(), &state);
  state.config_yaml = c.ToYaml();
  dist->BroadcastFromMain(*net);
  SetTrainMode(*net, c.freeze_bn);

  std::unique_ptr<RunLogs> logs;
  if (main) {
    fs::create_directories(run.out_dir + "/checkpoints");
    WriteFileAtomically(run.out_dir + "/config.yaml", c.ToYaml());
    logs = std::make_unique<RunLogs>(run.out_dir);
  }
  std::vector<std::pair<int, TermValues>> loss_history;
  std::vector<EvalRow> eval_history;
  const auto save = [&](const std::string& path) {
    state.rng_state = torch::globalContext().defaultGenerator(torch::kCPU).get_state();
    if (main) train::SaveTrainCheckpoint(path, *net, *optimizer, state);
    summary.last_checkpoint = path;
  };

  train::LossOptions loss_options;
  loss_options.lss_options.variant = c.lss_variant == "paper" ? train::LssVariant::kPaper : train::LssVariant::kOfficial;
  loss_options.lss_options.tau = c.lss_tau;
  loss_options.lss_options.ratio_threshold = c.lss_ratio_threshold;

  // The official pre-training pass: epoch-0 loss statistics for HTL (no gradients, train mode,
  // so BatchNorm statistics move as in the official code).
  if (run.resume.empty() && c.htl && c.e0_pass) {
    torch::NoGradGuard no_grad;
    loader.StartEpoch(static_cast<uint64_t>(c.seed) * 7919ULL + 1000003ULL, true, 0);
    std::unique_ptr<Progress> progress = MaybeProgress(show, "loss statistics", loader.NumBatches());
    TermValues sums{};
    for (int b = 0; b < loader.NumBatches(); ++b) {
      const std::vector<train::TrainFrame> frames = loader.Next();
      if (!frames.empty()) {
        const train::TrainBatch batch = train::Collate(frames);
        const TermValues v = ToValues(train::ComputeLosses(train::ForwardTrain(*net, batch), batch, loss_options));
        for (int k = 0; k < train::kNumLossTerms; ++k) sums[k] += v[k];
      }
      if (progress) progress->Advance();
    }
    if (progress) progress->Finish();
    const torch::Tensor t = ToTensor(sums);
    dist->AverageInPlace({t});
    state.last_epoch_loss = FromTensor(t / loader.NumBatches());
  }

  double step_seconds = 0;
  int64_t step_images = 0;
  for (int epoch = static_cast<int>(state.epoch); epoch < c.max_epoch; ++epoch) {
    const bool mid_epoch = state.batch_in_epoch > 0;
    if (!mid_epoch) {
      state.weights = c.htl ? state.htl.ComputeWeights(state.last_epoch_loss, epoch) : TermValues{1, 1, 1, 1, 1, 1, 1};
      state.partial_sums = {};
      // The LSS Gumbel noise: a stream per epoch and rank.
      torch::manual_seed(static_cast<uint64_t>(c.seed) * 1000003ULL + epoch + 7777ULL * dist->rank());
    } else if (state.rng_state.defined()) {
      at::Generator generator = torch::globalContext().defaultGenerator(torch::kCPU);
      generator.set_state(state.rng_state);
    }
    const double lr = c.lr.At(epoch);
    for (auto& group : optimizer->param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    loss_options.lss = c.lss && epoch >= c.LssStartEpoch();

    loader.StartEpoch(static_cast<uint64_t>(c.seed) * 7919ULL + epoch, true, static_cast<int>(state.batch_in_epoch));
    const int batches = loader.NumBatches();
    std::unique_ptr<Progress> progress = MaybeProgress(show, fmt::format("epoch {}/{}", epoch + 1, c.max_epoch), batches);
    if (progress && mid_epoch) progress->Advance(static_cast<int>(state.batch_in_epoch));
    const auto epoch_start = std::chrono::steady_clock::now();
    optimizer->zero_grad();
    TermValues sums = state.partial_sums;
    for (int b = static_cast<int>(state.batch_in_epoch); b < batches; ++b) {
      const std::vector<train::TrainFrame> frames = loader.Next();
      const auto t0 = std::chrono::steady_clock::now();
      if (!frames.empty()) {  // the last global batch may leave a rank without frames
        const train::TrainBatch batch = train::Collate(frames);
        const train::LossTerms terms = train::ComputeLosses(train::ForwardTrain(*net, batch), batch, loss_options);
        const torch::Tensor total = terms.Weighted(state.weights);
        ThrowIfNotFinite(terms, total, epoch + 1, b + 1);
        (total / c.accumulate).backward();
        const TermValues v = ToValues(terms);
        for (int k = 0; k < train::kNumLossTerms; ++k) sums[k] += v[k];
      }
      if ((b + 1) % c.accumulate == 0 || b + 1 == batches) {
        dist->AverageGradients(*net);
        optimizer->step();
        optimizer->zero_grad();
      }
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      step_images += static_cast<int64_t>(frames.size());
      state.batch_in_epoch = b + 1;
      if (progress) progress->Advance();
      if (dist->Any(run.stop && run.stop->load()) && b + 1 < batches) {
        const torch::Tensor t = ToTensor(sums);
        dist->AverageInPlace({t});
        state.partial_sums = FromTensor(t);
        save(run.out_dir + "/checkpoints/interrupted.pth");
        summary.interrupted = true;
        summary.images_per_second = step_images / std::max(step_seconds, 1e-9);
        return summary;
      }
    }
    if (progress) progress->Finish();
    const torch::Tensor t = ToTensor(sums);
    dist->AverageInPlace({t});
    const TermValues mean = FromTensor(t / batches);
    state.last_epoch_loss = mean;
    state.epoch = epoch + 1;
    state.batch_in_epoch = 0;
    state.partial_sums = {};
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_start).count();
    if (logs) logs->Epoch(epoch + 1, lr, seconds, train_ids.size() / seconds, loss_options.lss, mean, state.weights);
    loss_history.emplace_back(epoch, mean);
    summary.epoch_losses.push_back(std::vector<double>(mean.begin(), mean.end()));
    ++summary.epochs_done;

    const bool last = epoch + 1 == c.max_epoch;
    if (main && !val_ids.empty() && state.epoch >= c.eval_start && (state.epoch % c.eval_frequency == 0 || last)) {
      eval_history.push_back(EvaluateOnSplit(*net, c, root, val_ids, epoch + 1, run.quiet));
      SetTrainMode(*net, c.freeze_bn);
      logs->Eval(eval_history.back(), c.eval_classes);
    }
    if (state.epoch % c.save_frequency == 0 || last) {
      save(fmt::format("{}/checkpoints/checkpoint_epoch_{}.pth", run.out_dir, state.epoch));
    }
    if (main) WriteCurves(run.out_dir, loss_history, eval_history, c);
    if (dist->Any(run.stop && run.stop->load()) && !last) {
      save(run.out_dir + "/checkpoints/interrupted.pth");
      summary.interrupted = true;
      break;
    }
  }
  summary.images_per_second = step_images / std::max(step_seconds, 1e-9);
  return summary;
}

}  // namespace monolss::train
