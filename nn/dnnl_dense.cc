#include "nn/dnnl_dense.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>
#include <unordered_map>
#include <vector>

#include <ATen/Parallel.h>
#include <oneapi/dnnl/dnnl.hpp>

#include "nn/monolss_net.h"

namespace monolss::nn {

using dnnl::memory;
using Tag = memory::format_tag;
constexpr auto kF32 = memory::data_type::f32;

// oneDNN's native blocking: 16 channels with AVX-512 (where its Winograd convolutions exist),
// 8 with AVX2.
Tag BlockedLayout() {
  const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq");
  return avx512 ? Tag::nChw16c : Tag::nChw8c;
}

struct DnnlDense::Graph {
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  struct Step {
    dnnl::primitive primitive;
    std::unordered_map<int, memory> args;
  };
  std::vector<Step> steps;
  std::vector<memory> activations;  // the intermediate tensors, placed by PlaceActivations
  std::vector<std::unique_ptr<void, void (*)(void*)>> buffers;
  int64_t batch = 0, height = 0, width = 0;
  memory input;                     // the caller's NCHW image tensor
  memory level5, feature, heatmap;  // the caller's NCHW output tensors, set per run
};

// Builds the graph by walking the modules in the order of their torch forward.
struct DnnlBuilder {
  DnnlDense::Graph& g;
  bool winograd;
  Tag layout = BlockedLayout();

  memory Activation(int64_t channels, int64_t height, int64_t width) const {
    const memory m({{g.batch, channels, height, width}, kF32, layout}, g.engine, DNNL_MEMORY_NONE);
    g.activations.push_back(m);
    return m;
  }

  void Reorder(const memory& from, const memory& to) const {
    g.steps.push_back({dnnl::reorder(from, to), {{DNNL_ARG_FROM, from}, {DNNL_ARG_TO, to}}});
  }

  // relu?(conv(concat(inputs)) + bias [+ residual]): one convolution per input on its slice
  // of the weights, each after the first accumulating into the output.
  memory Conv(const std::vector<memory>& inputs, torch::nn::Conv2dImpl& conv, bool relu,
              const memory* residual = nullptr) const {
    const torch::Tensor weight = conv.weight.detach().contiguous();
    const int64_t out_channels = weight.size(0), k = weight.size(2);
    const int64_t stride = conv.options.stride()->at(0);
    const int64_t pad = c10::get<torch::ExpandingArray<2>>(conv.options.padding())->at(0);
    const memory::dims in = inputs[0].get_desc().dims();
    const int64_t oh = (in[2] + 2 * pad - k) / stride + 1, ow = (in[3] + 2 * pad - k) / stride + 1;
    const memory out = Activation(out_channels, oh, ow);
    if (residual) Reorder(*residual, out);
    const torch::Tensor bias = conv.bias.defined() ? conv.bias.detach().contiguous()
                                                   : torch::zeros({out_channels});
    int64_t offset = 0;
    for (size_t i = 0; i < inputs.size(); ++i) {
      const int64_t channels = inputs[i].get_desc().dims()[1];
      const torch::Tensor part = weight.slice(1, offset, offset + channels).contiguous();
      offset += channels;
      dnnl::post_ops ops;
      if (i > 0 || residual) ops.append_sum(1.f);
      if (relu && i + 1 == inputs.size()) ops.append_eltwise(1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);
      dnnl::primitive_attr attr;
      attr.set_post_ops(ops);
      const memory::desc weights_any({out_channels, channels, k, k}, kF32, Tag::any);
      const memory::desc bias_desc({out_channels}, kF32, Tag::x);
      const auto describe = [&](dnnl::algorithm algorithm) {
        const memory::dims strides = {stride, stride}, padding = {pad, pad};
        const auto d = i == 0 ? dnnl::convolution_forward::desc(
                                    dnnl::prop_kind::forward_inference, algorithm, inputs[i].get_desc(),
                                    weights_any, bias_desc, out.get_desc(), strides, padding, padding)
                              : dnnl::convolution_forward::desc(
                                    dnnl::prop_kind::forward_inference, algorithm, inputs[i].get_desc(),
                                    weights_any, out.get_desc(), strides, padding, padding);
        return dnnl::convolution_forward::primitive_desc(d, attr, g.engine);
      };
      dnnl::convolution_forward::primitive_desc pd;
      bool chosen = false;
      if (winograd && k == 3 && stride == 1 && channels % 16 == 0 && out_channels % 16 == 0) {
        try {
          pd = describe(dnnl::algorithm::convolution_winograd);
          chosen = true;
        } catch (const dnnl::error&) {  // not on this CPU: direct
        }
      }
      if (!chosen) pd = describe(dnnl::algorithm::convolution_direct);
      memory weights(pd.weights_desc(), g.engine);
      memory user({{out_channels, channels, k, k}, kF32, Tag::oihw}, g.engine, part.data_ptr());
      dnnl::reorder(user, weights).execute(g.stream, user, weights);
      g.stream.wait();  // before `part` goes
      DnnlDense::Graph::Step step{dnnl::convolution_forward(pd),
                                  {{DNNL_ARG_SRC, inputs[i]}, {DNNL_ARG_WEIGHTS, weights}, {DNNL_ARG_DST, out}}};
      if (i == 0) {
        const memory b(bias_desc, g.engine);
        std::memcpy(b.get_data_handle(), bias.data_ptr<float>(), out_channels * sizeof(float));
        step.args[DNNL_ARG_BIAS] = b;
      }
      g.steps.push_back(std::move(step));
    }
    return out;
  }

  memory Conv(const memory& input, torch::nn::Sequential& conv_first, bool relu) const {
    return Conv(std::vector<memory>{input}, *conv_first[0]->as<torch::nn::Conv2d>(), relu);
  }

  memory MaxPool(const memory& x, int64_t k) const {
    const memory::dims d = x.get_desc().dims();
    const memory out = Activation(d[1], d[2] / k, d[3] / k);
    const dnnl::pooling_forward::desc desc(dnnl::prop_kind::forward_inference, dnnl::algorithm::pooling_max,
                                           x.get_desc(), out.get_desc(), {k, k}, {k, k}, {0, 0}, {0, 0});
    g.steps.push_back({dnnl::pooling_forward({desc, g.engine}), {{DNNL_ARG_SRC, x}, {DNNL_ARG_DST, out}}});
    return out;
  }

  // The neck's depthwise ConvTranspose2d: kernel 4, stride 2, padding 1, no bias.
  memory Upsample(const memory& x, torch::nn::ConvTranspose2dImpl& up) const {
    TORCH_CHECK(up.options.kernel_size()->at(0) == 4 && up.options.stride()->at(0) == 2 &&
                    c10::get<torch::ExpandingArray<2>>(up.options.padding())->at(0) == 1,
                "DnnlDense: the neck upsamples by 2 only");  // its one shape: factor 2
    const memory::dims d = x.get_desc().dims();
    const memory out = Activation(d[1], 2 * d[2], 2 * d[3]);
    const dnnl::deconvolution_forward::desc desc(
        dnnl::prop_kind::forward_inference, dnnl::algorithm::deconvolution_direct, x.get_desc(),
        {{d[1], 1, 1, 4, 4}, kF32, Tag::any}, out.get_desc(), {2, 2}, {1, 1}, {1, 1});
    const dnnl::deconvolution_forward::primitive_desc pd(desc, g.engine);
    const torch::Tensor w = up.weight.detach().contiguous();
    memory weights(pd.weights_desc(), g.engine);
    memory user({{d[1], 1, 1, 4, 4}, kF32, Tag::goihw}, g.engine, w.data_ptr());
    dnnl::reorder(user, weights).execute(g.stream, user, weights);
    g.stream.wait();
    g.steps.push_back({dnnl::deconvolution_forward(pd),
                       {{DNNL_ARG_SRC, x}, {DNNL_ARG_WEIGHTS, weights}, {DNNL_ARG_DST, out}}});
    return out;
  }

  // BasicBlock: relu(conv2(relu(conv1(x))) + residual).
  memory Block(BasicBlockImpl& b, const memory& x, const memory& residual) const {
    const memory mid = Conv({x}, *b.conv1, true);
    return Conv({mid}, *b.conv2, true, &residual);
  }

  memory Tree(TreeImpl& t, const memory& x, std::vector<memory> children = {}) const {
    const memory bottom = t.stride_ > 1 ? MaxPool(x, t.stride_) : x;
    if (t.level_root_) children.push_back(bottom);
    if (t.levels_ == 1) {
      const memory res = t.project_ ? Conv(bottom, t.project_, false) : bottom;
      const memory x1 = Block(*t.block1_, x, res);
      const memory x2 = Block(*t.block2_, x1, x1);
      std::vector<memory> inputs = {x2, x1};
      inputs.insert(inputs.end(), children.begin(), children.end());
      return Conv(inputs, *t.root_->conv, true);
    }
    const memory x1 = Tree(*t.tree1_, x);
    children.push_back(x1);
    return Tree(*t.tree2_, x1, children);
  }

  std::vector<memory> Backbone(Dla34Impl& d, const memory& image) const {
    std::vector<memory> levels;
    memory x = Conv(image, d.base_layer, true);
    levels.push_back(x = Conv(x, d.level0, true));
    levels.push_back(x = Conv(x, d.level1, true));
    levels.push_back(x = Tree(*d.level2, x));
    levels.push_back(x = Tree(*d.level3, x));
    levels.push_back(x = Tree(*d.level4, x));
    levels.push_back(Tree(*d.level5, x));
    return levels;
  }

  memory Neck(DlaUpImpl& up, std::vector<memory> layers) const {
    const int n = static_cast<int>(layers.size());
    for (int i = 0; i < n - 1; ++i) {
      IdaUpImpl& ida = *up.ida_[i];
      const int first = n - i - 2;
      for (int j = first + 1; j < n; ++j) {
        const size_t m = j - first - 1;
        const memory projected = Conv({layers[j]}, *ida.proj_[m]->conv, true);
        const memory upsampled = Upsample(projected, *ida.up_[m]);
        layers[j] = Conv({layers[j - 1], upsampled}, *ida.node_[m]->conv, true);
      }
    }
    return layers.back();
  }

  // Intermediate tensors share buffers: each takes the smallest free buffer that fits at its
  // first step and gives it back after its last, so memory follows the widest point of the graph.
  void PlaceActivations() const {
    std::unordered_map<dnnl_memory_t, std::pair<size_t, size_t>> span;  // first and last step
    for (size_t s = 0; s < g.steps.size(); ++s) {
      for (const auto& [arg, m] : g.steps[s].args) span.try_emplace(m.get(), s, s).first->second.second = s;
    }
    std::vector<memory> order = g.activations;
    std::sort(order.begin(), order.end(),
              [&](const memory& a, const memory& b) { return span.at(a.get()).first < span.at(b.get()).first; });
    struct Buffer {
      size_t bytes;
      void* data;
      bool free;
    };
    std::vector<Buffer> pool;
    std::vector<std::pair<size_t, size_t>> in_use;  // (last step, pool index)
    for (memory& m : order) {
      const auto [first, last] = span.at(m.get());
      for (auto it = in_use.begin(); it != in_use.end();) {
        if (it->first < first) {
          pool[it->second].free = true;
          it = in_use.erase(it);
        } else {
          ++it;
        }
      }
      const size_t bytes = m.get_desc().get_size();
      size_t best = pool.size();
      for (size_t i = 0; i < pool.size(); ++i) {
        if (pool[i].free && pool[i].bytes >= bytes && (best == pool.size() || pool[i].bytes < pool[best].bytes)) best = i;
      }
      if (best == pool.size()) {
        void* data = std::aligned_alloc(64, (bytes + 63) / 64 * 64);
        if (!data) throw std::bad_alloc();
        g.buffers.emplace_back(data, std::free);
        pool.push_back({bytes, data, false});
      }
      pool[best].free = false;
      in_use.emplace_back(last, best);
      m.set_data_handle(pool[best].data);
    }
  }

  // The caller's NCHW tensor behind `user` receives `from`.
  memory Output(const memory& from) const {
    memory user({from.get_desc().dims(), kF32, Tag::nchw}, g.engine, DNNL_MEMORY_NONE);
    Reorder(from, user);
    return user;
  }
};

DnnlDense::DnnlDense(MonoLssNetImpl& net, int64_t batch, int64_t height, int64_t width, bool winograd)
    : graph_(std::make_unique<Graph>()) {
  torch::NoGradGuard no_grad;
  Graph& g = *graph_;
  g.batch = batch, g.height = height, g.width = width;
  const DnnlBuilder b{g, winograd};
  g.input = memory({{batch, 3, height, width}, kF32, Tag::nchw}, g.engine, DNNL_MEMORY_NONE);
  const std::vector<memory> levels = b.Backbone(*net.backbone, g.input);
  const memory feature = b.Neck(*net.feat_up, std::vector<memory>(levels.begin() + 2, levels.end()));
  auto& head = *net.heatmap;
  const memory hidden = b.Conv({feature}, *head[0]->as<torch::nn::Conv2d>(), true);
  const memory heat = b.Conv({hidden}, *head[2]->as<torch::nn::Conv2d>(), false);
  g.level5 = b.Output(levels[5]);
  g.feature = b.Output(feature);
  g.heatmap = b.Output(heat);
  b.PlaceActivations();
}

DnnlDense::~DnnlDense() = default;

bool DnnlDense::Accepts(const torch::Tensor& input) const {
  return input.dim() == 4 && input.size(0) == graph_->batch && input.size(1) == 3 &&
         input.size(2) == graph_->height && input.size(3) == graph_->width &&
         input.scalar_type() == torch::kFloat32;
}

DenseOutputs DnnlDense::Run(const torch::Tensor& input) {
  Graph& g = *graph_;
  TORCH_CHECK(Accepts(input), "DnnlDense: the graph was built for another input shape");
  at::set_num_threads(at::get_num_threads());  // oneDNN reads OpenMP's count of this thread
  const torch::Tensor image = input.contiguous();
  const auto nchw = [](const memory& m) {
    const memory::dims d = m.get_desc().dims();
    return torch::empty({d[0], d[1], d[2], d[3]});
  };
  DenseOutputs out;
  out.backbone_level5 = nchw(g.level5);
  out.feature = nchw(g.feature);
  out.heatmap_logits = nchw(g.heatmap);
  g.input.set_data_handle(image.data_ptr());
  g.level5.set_data_handle(out.backbone_level5.data_ptr());
  g.feature.set_data_handle(out.feature.data_ptr());
  g.heatmap.set_data_handle(out.heatmap_logits.data_ptr());
  for (Graph::Step& step : g.steps) step.primitive.execute(g.stream, step.args);
  g.stream.wait();
  return out;
}

}  // namespace monolss::nn
