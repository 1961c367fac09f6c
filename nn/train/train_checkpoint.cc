#include "monolss/nn/train/internal/train_checkpoint.h"

#include "monolss/core/error.h"
#include "monolss/nn/train/internal/state_dict.h"
#include "monolss/nn/torchio/torch_file_writer.h"
#include "monolss/nn/train/internal/torch_tensors.h"

namespace monolss::train {
namespace {

using torchio::pickle::Value;
using torchio::pickle::ValuePtr;

ValuePtr Float(double f) {
  ValuePtr v = NewValue(Value::Kind::kFloat);
  v->f = f;
  return v;
}
ValuePtr Bool(bool b) {
  ValuePtr v = NewValue(Value::Kind::kBool);
  v->b = b;
  return v;
}
ValuePtr Terms(const TermValues& t) {
  ValuePtr v = NewValue(Value::Kind::kList);
  for (double x : t) v->items.push_back(Float(x));
  return v;
}
void Put(const ValuePtr& dict, const std::string& key, ValuePtr value) {
  dict->dict.emplace_back(Str(key), std::move(value));
}

std::string StateKey(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

double Number(const ValuePtr& v, const std::string& what, const std::string& source) {
  if (v && v->kind == Value::Kind::kFloat) return v->f;
  if (v && v->kind == Value::Kind::kInt) return static_cast<double>(v->i);
  throw Error(source + ": checkpoint field " + what + " is missing or not a number");
}

TermValues ReadTerms(const ValuePtr& v, const std::string& what, const std::string& source) {
  if (!v || v->kind != Value::Kind::kList || v->items.size() != kHtlTerms) {
    throw Error(source + ": checkpoint field " + what + " must be a list of " + std::to_string(kHtlTerms));
  }
  TermValues t{};
  for (int i = 0; i < kHtlTerms; ++i) t[i] = Number(v->items[i], what, source);
  return t;
}

}  // namespace

std::unique_ptr<torch::optim::Adam> MakeOfficialAdam(MonoLssNetImpl& net, double lr, double weight_decay, double eps) {
  std::vector<torch::Tensor> biases, weights;
  for (const auto& p : net.named_parameters()) {
    (p.key().find("bias") != std::string::npos ? biases : weights).push_back(p.value());
  }
  const auto options = torch::optim::AdamOptions(lr).betas({0.9, 0.999}).eps(eps);
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(biases, std::make_unique<torch::optim::AdamOptions>(torch::optim::AdamOptions(options).weight_decay(0)));
  groups.emplace_back(weights, std::make_unique<torch::optim::AdamOptions>(
                                   torch::optim::AdamOptions(options).weight_decay(weight_decay)));
  return std::make_unique<torch::optim::Adam>(std::move(groups), options);
}

void SaveTrainCheckpoint(const std::string& path, MonoLssNetImpl& net, torch::optim::Adam& opt,
                         const TrainerState& s) {
  std::map<std::string, torchio::TorchStorage> storages;
  ValuePtr root = NewValue(Value::Kind::kDict);
  Put(root, "epoch", IntValue(s.epoch));
  Put(root, "model_state", ModelStateValue(net, &storages));

  ValuePtr state = NewValue(Value::Kind::kDict), groups = NewValue(Value::Kind::kList);
  int64_t index = 0;
  for (auto& group : opt.param_groups()) {
    const auto& o = static_cast<const torch::optim::AdamOptions&>(group.options());
    ValuePtr g = NewValue(Value::Kind::kDict), params = NewValue(Value::Kind::kList);
    for (const torch::Tensor& p : group.params()) {
      const auto it = opt.state().find(StateKey(p));
      if (it != opt.state().end()) {
        const auto& ps = static_cast<const torch::optim::AdamParamState&>(*it->second);
        ValuePtr entry = NewValue(Value::Kind::kDict);
        // torch >= 1.12 keeps `step` as a 0-dim float tensor.
        Put(entry, "step", TensorValue(torch::tensor(static_cast<float>(ps.step())), &storages));
        Put(entry, "exp_avg", TensorValue(ps.exp_avg(), &storages));
        Put(entry, "exp_avg_sq", TensorValue(ps.exp_avg_sq(), &storages));
        state->dict.emplace_back(IntValue(index), entry);
      }
      params->items.push_back(IntValue(index++));
    }
    ValuePtr betas = NewValue(Value::Kind::kTuple);
    betas->items = {Float(std::get<0>(o.betas())), Float(std::get<1>(o.betas()))};
    Put(g, "lr", Float(o.lr()));
    Put(g, "betas", betas);
    Put(g, "eps", Float(o.eps()));
    Put(g, "weight_decay", Float(o.weight_decay()));
    Put(g, "amsgrad", Bool(o.amsgrad()));
    Put(g, "maximize", Bool(false));
    Put(g, "foreach", NewValue(Value::Kind::kNone));
    Put(g, "capturable", Bool(false));
    Put(g, "differentiable", Bool(false));
    Put(g, "fused", Bool(false));
    Put(g, "params", params);
    groups->items.push_back(g);
  }
  ValuePtr optimizer = NewValue(Value::Kind::kDict);
  Put(optimizer, "state", state);
  Put(optimizer, "param_groups", groups);
  Put(root, "optimizer_state", optimizer);

  ValuePtr ours = NewValue(Value::Kind::kDict);
  Put(ours, "batch_in_epoch", IntValue(s.batch_in_epoch));
  Put(ours, "partial_sums", Terms(s.partial_sums));
  Put(ours, "weights", Terms(s.weights));
  Put(ours, "last_epoch_loss", Terms(s.last_epoch_loss));
  ValuePtr past = NewValue(Value::Kind::kList);
  for (const TermValues& t : s.htl.past) past->items.push_back(Terms(t));
  Put(ours, "htl_past", past);
  Put(ours, "htl_init_diff", s.htl.has_init ? Terms(s.htl.init_diff) : NewValue(Value::Kind::kNone));
  if (s.rng_state.defined()) Put(ours, "rng_state", TensorValue(s.rng_state, &storages));
  Put(ours, "config", Str(s.config_yaml));
  Put(root, "monolss", ours);
  torchio::WriteTorchFile(path, root, storages);
}

void LoadTrainCheckpoint(const std::string& path, MonoLssNetImpl& net, torch::optim::Adam* opt,
                         TrainerState* s) {
  const torchio::TorchFile file = torchio::ReadTorchFile(path);
  LoadStateDict(net, file, path);
  if (!opt) return;
  train::TorchTensors tensors(file);
  s->epoch = static_cast<int64_t>(Number(file.root->Get("epoch"), "epoch", path));
  const ValuePtr optimizer = file.root->Get("optimizer_state");
  if (!optimizer || optimizer->kind != Value::Kind::kDict) throw Error(path + ": no optimizer_state to resume from");
  const ValuePtr state = optimizer->Get("state"), groups = optimizer->Get("param_groups");
  if (!state || state->kind != Value::Kind::kDict || !groups || groups->kind != Value::Kind::kList ||
      groups->items.size() != opt->param_groups().size()) {
    throw Error(path + ": optimizer_state does not have the official two parameter groups");
  }
  std::map<int64_t, ValuePtr> entries;
  for (const auto& [k, v] : state->dict) {
    if (k->kind != Value::Kind::kInt || v->kind != Value::Kind::kDict) throw Error(path + ": bad optimizer state entry");
    entries[k->i] = v;
  }
  torch::NoGradGuard no_grad;
  int64_t index = 0;
  for (size_t gi = 0; gi < groups->items.size(); ++gi) {
    auto& group = opt->param_groups()[gi];
    const ValuePtr params = groups->items[gi]->Get("params");
    if (!params || params->items.size() != group.params().size()) {
      throw Error(path + ": optimizer parameter group " + std::to_string(gi) + " does not match the network");
    }
    auto& o = static_cast<torch::optim::AdamOptions&>(group.options());
    o.lr(Number(groups->items[gi]->Get("lr"), "lr", path));
    o.weight_decay(Number(groups->items[gi]->Get("weight_decay"), "weight_decay", path));
    for (const torch::Tensor& p : group.params()) {
      const auto it = entries.find(index++);
      if (it == entries.end()) continue;
      const ValuePtr step = it->second->Get("step"), avg = it->second->Get("exp_avg"),
                     avg_sq = it->second->Get("exp_avg_sq");
      if (!step || !avg || !avg_sq || avg->kind != Value::Kind::kTensor || avg_sq->kind != Value::Kind::kTensor) {
        throw Error(path + ": optimizer state " + std::to_string(it->first) + " lacks step/exp_avg/exp_avg_sq");
      }
      auto ps = std::make_unique<torch::optim::AdamParamState>();
      // torch < 1.12 wrote step as an int, later versions as a 0-dim tensor.
      ps->step(step->kind == Value::Kind::kTensor ? static_cast<int64_t>(tensors.Get(step->tensor).item<double>())
                                                  : static_cast<int64_t>(Number(step, "step", path)));
      const torch::Tensor a = tensors.Get(avg->tensor), b = tensors.Get(avg_sq->tensor);
      if (a.sizes() != p.sizes() || b.sizes() != p.sizes()) {
        throw Error(path + ": optimizer state " + std::to_string(it->first) + " has the wrong shape");
      }
      ps->exp_avg(a.to(p.dtype()).clone());
      ps->exp_avg_sq(b.to(p.dtype()).clone());
      opt->state()[StateKey(p)] = std::move(ps);
    }
  }
  const ValuePtr ours = file.root->Get("monolss");
  if (!ours) return;  // an official checkpoint: resume at its epoch
  s->batch_in_epoch = static_cast<int64_t>(Number(ours->Get("batch_in_epoch"), "batch_in_epoch", path));
  s->partial_sums = ReadTerms(ours->Get("partial_sums"), "partial_sums", path);
  s->weights = ReadTerms(ours->Get("weights"), "weights", path);
  s->last_epoch_loss = ReadTerms(ours->Get("last_epoch_loss"), "last_epoch_loss", path);
  s->htl.past.clear();
  if (const ValuePtr past = ours->Get("htl_past"); past && past->kind == Value::Kind::kList) {
    for (const ValuePtr& t : past->items) s->htl.past.push_back(ReadTerms(t, "htl_past", path));
  }
  const ValuePtr init = ours->Get("htl_init_diff");
  s->htl.has_init = init && init->kind == Value::Kind::kList;
  if (s->htl.has_init) s->htl.init_diff = ReadTerms(init, "htl_init_diff", path);
  if (const ValuePtr rng = ours->Get("rng_state"); rng && rng->kind == Value::Kind::kTensor) {
    s->rng_state = tensors.Get(rng->tensor).clone();
  }
  if (const ValuePtr c = ours->Get("config"); c && c->kind == Value::Kind::kString) s->config_yaml = c->s;
}

}  // namespace monolss::train
