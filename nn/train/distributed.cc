#include "monolss/nn/train/internal/distributed.h"

#include <cstdlib>
#include <string>

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include "monolss/core/error.h"

namespace monolss::train {
namespace {

int EnvInt(const char* name, int fallback, int low, int high) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end || x < low || x > high) {
    throw Error(std::string("distributed training: ") + name + "='" + v + "' is not an integer in " +
                std::to_string(low) + ".." + std::to_string(high));
  }
  return static_cast<int>(x);
}

}  // namespace

struct Distributed::Group {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
};

Distributed::~Distributed() = default;

std::unique_ptr<Distributed> Distributed::FromEnvironment() {
  std::unique_ptr<Distributed> d(new Distributed());
  d->world_ = EnvInt("WORLD_SIZE", 1, 1, 65536);
  d->rank_ = EnvInt("RANK", 0, 0, d->world_ - 1);
  if (d->world_ == 1) return d;
  const char* addr = std::getenv("MASTER_ADDR");
  if (!addr || !*addr) throw Error("distributed training: MASTER_ADDR is not set (WORLD_SIZE > 1)");
  const int port = EnvInt("MASTER_PORT", -1, 1, 65535);
  if (port < 0) throw Error("distributed training: MASTER_PORT is not set (WORLD_SIZE > 1)");
  try {
    d->group_ = std::make_unique<Group>();
    c10d::TCPStoreOptions store_options;
    store_options.port = static_cast<uint16_t>(port);
    store_options.isServer = d->rank_ == 0;
    store_options.numWorkers = d->world_;
    store_options.timeout = std::chrono::minutes(5);
    d->group_->store = c10::make_intrusive<c10d::TCPStore>(addr, store_options);
    auto options = c10d::ProcessGroupGloo::Options::create(std::chrono::minutes(30));
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(addr));
    options->threads = 2;
    d->group_->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(d->group_->store, d->rank_, d->world_, options);
  } catch (const std::exception& e) {
    throw Error(std::string("distributed training: cannot form the group at ") + addr + ":" + std::to_string(port) +
                ": " + e.what());
  }
  return d;
}

void Distributed::AverageInPlace(const std::vector<torch::Tensor>& tensors) {
  if (world_ == 1 || tensors.empty()) return;
  std::vector<torch::Tensor> flat_parts;
  for (const torch::Tensor& t : tensors) flat_parts.push_back(t.reshape({-1}));
  std::vector<torch::Tensor> buffer{torch::cat(flat_parts)};
  group_->pg->allreduce(buffer)->wait();
  buffer[0].div_(world_);
  int64_t offset = 0;
  for (const torch::Tensor& t : tensors) {
    t.copy_(buffer[0].slice(0, offset, offset + t.numel()).view_as(t));
    offset += t.numel();
  }
}

void Distributed::AverageGradients(torch::nn::Module& module) {
  if (world_ == 1) return;
  torch::NoGradGuard no_grad;
  // Parameters outside the graph (unused modules; the 3D heads on a rank without RoIs) have no
  // gradient. A rank's zeros stand in for them, and a parameter without a gradient on every rank
  // keeps none, so that Adam skips it exactly as in a single process.
  std::vector<torch::Tensor> params, grads;
  for (auto& p : module.parameters()) {
    if (p.requires_grad()) params.push_back(p);
  }
  torch::Tensor defined = torch::zeros({static_cast<int64_t>(params.size())});
  for (size_t i = 0; i < params.size(); ++i) {
    defined[i] = params[i].grad().defined() ? 1.0f : 0.0f;
    grads.push_back(params[i].grad().defined() ? params[i].grad() : torch::zeros_like(params[i]));
  }
  grads.push_back(defined);
  AverageInPlace(grads);
  for (size_t i = 0; i < params.size(); ++i) {
    if (defined[i].item<float>() == 0) {
      params[i].mutable_grad() = torch::Tensor();
    } else if (!params[i].grad().defined()) {
      params[i].mutable_grad() = grads[i];
    }
  }
}

void Distributed::BroadcastFromMain(torch::nn::Module& module) {
  if (world_ == 1) return;
  torch::NoGradGuard no_grad;
  for (auto& t : module.parameters()) {
    std::vector<torch::Tensor> v{t.data()};
    group_->pg->broadcast(v)->wait();
  }
  for (auto& t : module.buffers()) {
    std::vector<torch::Tensor> v{t};
    group_->pg->broadcast(v)->wait();
  }
}

bool Distributed::Any(bool flag) {
  if (world_ == 1) return flag;
  std::vector<torch::Tensor> v{torch::tensor({flag ? 1.0f : 0.0f})};
  group_->pg->allreduce(v)->wait();
  return v[0].item<float>() > 0;
}

}  // namespace monolss::train
