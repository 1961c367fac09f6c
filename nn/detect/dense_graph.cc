#include "monolss/nn/detect/internal/dense_graph.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <new>
#include <string>
#include <unordered_map>

#include <oneapi/dnnl/dnnl.hpp>

#include "monolss/nn/detect/internal/stem_conv.h"
#include "monolss/nn/detect/internal/vector_isa.h"
#include "monolss/nn/detect/internal/winograd.h"

namespace monolss::detect {

using dnnl::memory;
using Tag = memory::format_tag;
constexpr auto kF32 = memory::data_type::f32;

namespace {

// oneDNN's native blocking: 16 channels with AVX-512 (where its Winograd convolutions exist),
// 8 with AVX2 and below. Taken from the ISA oneDNN itself will use, which ONEDNN_MAX_CPU_ISA may
// cap below the CPU's: its AVX2 kernels on a 16-channel layout would fall back to slow ones.
Tag BlockedLayout() {
  switch (dnnl::get_effective_cpu_isa()) {
    case dnnl::cpu_isa::avx512_core:
    case dnnl::cpu_isa::avx512_core_vnni:
    case dnnl::cpu_isa::avx512_core_bf16:
    case dnnl::cpu_isa::avx512_core_amx:
      return Tag::nChw16c;
    default:
      return Tag::nChw8c;
  }
}

// Where the engine's Winograd takes F(6x6,3x3) by default: the layers where its rounding keeps
// every parity tap well within its tolerance on every oneDNN path (AVX-512, AVX2, AVX,
// SSE4.1), measured against the official fixture: the heatmap head's 3x3, the neck's last
// stage at 96 x 320 (F6 11-22 % faster there than F4) and the nodes of its middle stage at
// 48 x 160 (ida_1: per node 1.0 ms faster on the AVX2 path and 0.4 ms with AVX-512 of a Zen 5,
// 7 MB more weights). With these the neck feature uses 69-72 % of its tolerance on those paths.
// F6 on every layer took it to 114 %, on backbone levels 2 and 3 as well to 97-104 %.
bool F6KeepsParity(const std::string& layer) {
  return layer == "heatmap.0" || layer.rfind("feat_up.ida_2.", 0) == 0 || layer.rfind("feat_up.ida_1.node_", 0) == 0;
}

// Whether a stride-1 Winograd layer keeps its 3x3 kernels (WinogradWeights::kKernels) rather
// than every point's transformed weights: where those come to 144 KB or more per output tile at
// F4 (in x out >= 1024 x tiles). Each run reads such weights from memory for few products, and
// transforming the kernels costs less than that reading. Measured in the network on a Zen 5
// (`monolss_detect_bench --layers 1`), kept against transformed: backbone level 5's blocks (30
// tiles, 37 MB each) 2.0-2.1 against 2.1-2.3 ms with AVX-512 and 3.5-3.7 against 3.6-3.9 ms on
// the AVX2 path; ida_0's projection and node 0.1-0.5 ms faster. Backbone level 4's blocks (120
// tiles, 256 -> 256, 9 MB each, read once per run) took 6 % longer kept, so they are not. The
// kept layers hold 38 MB instead of 151 MB.
bool KernelsKeptPay(int64_t in_channels, int64_t out_channels, int64_t tiles) {
  return in_channels * out_channels >= 1024 * tiles;
}

// The largest scratchpad a Winograd convolution may take; above it the convolution is direct.
constexpr size_t kWinogradScratchpadBudget = size_t{64} << 20;

}  // namespace

struct DenseGraph::Graph {
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  using Args = std::unordered_map<int, memory>;
  struct Step {
    dnnl::primitive primitive;  // or, when `own` is set, the engine's own kernel
    Args args;
    std::function<void(const Args&)> own;
    // The primitive's scratchpad: user-managed, so that graphs (Detectors) may run at once in
    // several threads (oneDNN's library-managed scratchpad is shared by all primitives).
    memory::desc scratchpad;
    std::string name, algorithm;  // for profiles
    double macs = 0;
  };
  std::vector<Step> steps;
  std::vector<memory> activations;  // the intermediate tensors, placed by PlaceActivations
  std::shared_ptr<WinogradScratch> winograd_scratch = std::make_shared<WinogradScratch>();
  std::vector<std::unique_ptr<void, void (*)(void*)>> buffers;
  memory input;                     // the caller's NCHW image
  memory level5, feature, heatmap;  // NCHW outputs, into `maps`
  DenseMaps maps;
};

namespace {

dnnl::primitive_attr UserScratchpad(dnnl::primitive_attr attr = {}) {
  attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
  return attr;
}

void Execute(DenseGraph::Graph& g, const DenseGraph::Graph::Step& step) {
  if (step.own) {
    step.own(step.args);
  } else {
    step.primitive.execute(g.stream, step.args);
    g.stream.wait();
  }
}

// Builds the graph by walking the network in the order of the official forward.
struct Builder {
  using Step = DenseGraph::Graph::Step;
  using Args = DenseGraph::Graph::Args;
  DenseGraph::Graph& g;
  NetworkWeights& weights;
  GraphOptions options;
  Tag layout = BlockedLayout();

  int64_t Block() const { return layout == Tag::nChw16c ? 16 : 8; }
  // The path of the engine's own kernels for this layout.
  VectorIsa Isa() const { return BestVectorIsa(static_cast<int>(Block()), options.winograd_isa); }

  memory Activation(int64_t channels, int64_t height, int64_t width) const {
    const memory m({{1, channels, height, width}, kF32, layout}, g.engine, DNNL_MEMORY_NONE);
    g.activations.push_back(m);
    return m;
  }

  template <typename Primitive, typename PrimitiveDesc>
  Step Make(const PrimitiveDesc& pd, Args args, std::string name, double macs = 0) const {
    Step step;
    step.primitive = Primitive(pd);
    step.args = std::move(args);
    step.scratchpad = pd.scratchpad_desc();
    step.name = std::move(name);
    step.algorithm = pd.impl_info_str();
    step.macs = macs;
    return step;
  }

  void Add(Step step) const { g.steps.push_back(std::move(step)); }

  Step MakeReorder(const memory& from, const memory& to, std::string name) const {
    Step step = Make<dnnl::reorder>(dnnl::reorder::primitive_desc(from, to, UserScratchpad()),
                                    {{DNNL_ARG_FROM, from}, {DNNL_ARG_TO, to}}, std::move(name));
    step.algorithm = "reorder";
    return step;
  }

  // Weights into the layout a primitive chose, once, at build time.
  void ReorderNow(memory& from, memory& to) const {
    const dnnl::reorder::primitive_desc pd(from, to, UserScratchpad());
    const memory scratch(pd.scratchpad_desc(), g.engine);
    dnnl::reorder(pd).execute(g.stream, {{DNNL_ARG_FROM, from}, {DNNL_ARG_TO, to}, {DNNL_ARG_SCRATCHPAD, scratch}});
    g.stream.wait();
  }

  // relu?(conv(concat(inputs)) + bias [+ residual]) by the algorithm the options ask for.
  memory Conv(const std::string& name, const std::vector<memory>& inputs, const ConvLayer& conv, bool relu,
              const memory* residual = nullptr) const {
    const int64_t k = conv.kernel, stride = conv.stride, pad = conv.padding;
    const memory::dims in = inputs[0].get_desc().dims();
    const int64_t oh = (in[2] + 2 * pad - k) / stride + 1, ow = (in[3] + 2 * pad - k) / stride + 1;
    const memory out = Activation(conv.out_channels, oh, ow);
    std::vector<int64_t> in_channels_of;
    for (const memory& x : inputs) in_channels_of.push_back(x.get_desc().dims()[1]);
    const int64_t input_block = inputs[0].get() == g.input.get() ? 1 : Block();  // the image is plain
    const OwnKernel own_kernel = OwnKernelFor(conv, in_channels_of, input_block, residual != nullptr);
    const ConvolutionAlgorithm choice = Choice();
    const auto own = [&]() -> std::vector<Step> {
      if (own_kernel == OwnKernel::kDirect) return {OwnDirect(name, inputs[0], input_block, conv, relu, out)};
      if (own_kernel == OwnKernel::kWinograd) return {OwnWinograd(name, inputs, conv, relu, residual, out)};
      return {};
    };
    if (choice == ConvolutionAlgorithm::kOwnWinograd) {
      if (std::vector<Step> steps = own(); !steps.empty()) {
        Add(std::move(steps[0]));
        return out;
      }
    }
    const bool onednn_winograd = choice == ConvolutionAlgorithm::kFastest || choice == ConvolutionAlgorithm::kOnednnWinograd;
    std::vector<Step> onednn = OnednnConv(name, inputs, conv, relu, residual, out, onednn_winograd);
    if (choice == ConvolutionAlgorithm::kFastest) {
      if (std::vector<Step> steps = own(); !steps.empty() && Seconds(steps) < Seconds(onednn)) onednn = std::move(steps);
    }
    for (Step& step : onednn) Add(std::move(step));
    return out;
  }

  // Which of the engine's own kernels runs a layer: its direct one where that applies and its
  // Winograd does not or is slower, else its Winograd where that applies (stride-1, padding-1
  // 3x3), else neither.
  enum class OwnKernel { kNone, kDirect, kWinograd };
  OwnKernel OwnKernelFor(const ConvLayer& conv, const std::vector<int64_t>& in_channels_of, int64_t input_block,
                         bool residual) const {
    const bool winograd = conv.kernel == 3 && conv.padding == 1 &&
                          (conv.stride == 1 || (conv.stride == 2 && StrideTwoWinogradPays(conv.in_channels))) &&
                          WinogradRuns(conv.out_channels, in_channels_of, static_cast<int>(Block()));
    const bool direct = in_channels_of.size() == 1 && !residual &&
                        StemConvRuns(conv.in_channels, conv.out_channels, conv.kernel, conv.stride, conv.padding,
                                     input_block);
    if (direct && (!winograd || DirectBeatsWinograd(conv.in_channels))) return OwnKernel::kDirect;
    return winograd ? OwnKernel::kWinograd : OwnKernel::kNone;
  }

  // The algorithm the options ask for, `auto` resolved for this CPU.
  ConvolutionAlgorithm Choice() const {
    if (options.convolutions != ConvolutionAlgorithm::kAuto) return options.convolutions;
    return Isa() != VectorIsa::kPortable ? ConvolutionAlgorithm::kOwnWinograd : ConvolutionAlgorithm::kOnednnWinograd;
  }

  // relu(conv(inputs) + bias), then the 1x1 `pointwise` (no ReLU): where the engine's Winograd
  // runs the 3x3, one step with the 1x1 fused into it, so that the 3x3's output is never
  // stored (the heatmap head: 31 MB of it, and 1.2-1.6 ms of the 1x1 on its own); else two.
  memory ConvThenPointwise(const std::string& name, const memory& input, const ConvLayer& conv,
                           const std::string& pointwise_name, const ConvLayer& pointwise) const {
    const memory::dims in = input.get_desc().dims();
    const bool fuses = Choice() == ConvolutionAlgorithm::kOwnWinograd &&
                       OwnKernelFor(conv, {conv.in_channels}, Block(), false) == OwnKernel::kWinograd &&
                       pointwise.kernel == 1 && pointwise.in_channels == conv.out_channels &&
                       pointwise.out_channels <= Block();
    if (!fuses) return Conv(pointwise_name, {Conv(name, {input}, conv, true)}, pointwise, false);
    const memory out = Activation(pointwise.out_channels, in[2], in[3]);
    Step step = OwnWinograd(name, {input}, conv, true, nullptr, out, &pointwise);
    step.name += " + " + pointwise_name;
    step.algorithm += " + 1x1";
    step.macs += static_cast<double>(pointwise.out_channels) * pointwise.in_channels * in[2] * in[3];
    Add(std::move(step));
    return out;
  }

  // Whether the engine's direct convolution beats its Winograd on a 3x3 of `in_channels`, by
  // the kernels' measurements (monolss_winograd_bench): backbone.level0 (16 -> 16 at 384 x 1280)
  // took 5.5 against 6.6-8.5 ms on AVX-512 (its Winograd transforms of 16 channels cost as much
  // as the products), 11.0 against 9.1 ms on the AVX2 path (a Zen 5).
  bool DirectBeatsWinograd(int64_t in_channels) const { return Isa() == VectorIsa::kAvx512 && in_channels <= 16; }

  // Whether the engine's stride-2 Winograd runs a stride-2 3x3 of `in_channels` (measured in the
  // network, `monolss_detect_bench --layers 1`, against oneDNN's direct convolution on a Zen 5):
  // backbone levels 2 to 4 (32 -> 64, 64 -> 128, 128 -> 256) took 4.7, 4.0 and 3.9 against 5.4,
  // 5.3 and 5.1 ms on the AVX2 path, 3.0, 2.4 and 2.5 against 3.1, 2.9 and 2.8 ms with AVX-512.
  // Level 5 (256 -> 512): 3.7 against 5.2 and 2.3 against 3.0 ms, for 19 MB of transformed
  // weights (room made by KernelsKeptPay). Not level 1 (16 -> 32 at 192 x 640: 6.2 against 5.5
  // and 4.2 against 3.4 ms), where the transforms of 16 channels cost more than the products
  // they save.
  static bool StrideTwoWinogradPays(int64_t in_channels) { return in_channels >= 32; }

  // The engine's direct convolution (stem_conv.h) as one step: the plain image in, or a blocked
  // activation.
  Step OwnDirect(const std::string& name, const memory& input, int64_t input_block, const ConvLayer& conv, bool relu,
                 const memory& out) const {
    const memory::dims d = out.get_desc().dims();
    const VectorIsa isa = Isa();
    const auto kernel = std::make_shared<StemConv>(conv.weight, conv.bias, conv.out_channels, conv.in_channels,
                                                   static_cast<int>(conv.kernel), d[2], d[3],
                                                   static_cast<int>(Block()), isa, static_cast<int>(input_block));
    Step step;
    step.args[DNNL_ARG_SRC] = input;
    step.args[DNNL_ARG_DST] = out;
    step.own = [kernel, relu](const Args& args) {
      kernel->Run(static_cast<const float*>(args.at(DNNL_ARG_SRC).get_data_handle()),
                  static_cast<float*>(args.at(DNNL_ARG_DST).get_data_handle()), relu);
    };
    step.name = name;
    step.algorithm = std::string("direct:") + VectorIsaName(isa) + " (own)";
    step.macs = static_cast<double>(conv.out_channels) * conv.in_channels * conv.kernel * conv.kernel * d[2] * d[3];
    return step;
  }

  // The engine's own Winograd convolution as one step (winograd.h), `pointwise` (may be null)
  // fused into it.
  Step OwnWinograd(const std::string& name, const std::vector<memory>& inputs, const ConvLayer& conv, bool relu,
                   const memory* residual, const memory& out, const ConvLayer* pointwise = nullptr) const {
    const memory::dims d = out.get_desc().dims(), in = inputs[0].get_desc().dims();
    const VectorIsa isa = Isa();
    const int stride = static_cast<int>(conv.stride);
    const int tile = stride == 2                    ? 4
                     : options.winograd_tile != 0 ? options.winograd_tile
                     : F6KeepsParity(name)        ? 6
                                                  : 4;
    const int64_t tiles = (d[2] + 3) / 4 * ((d[3] + 3) / 4);  // at F4
    const WinogradWeights kept = stride == 1 && KernelsKeptPay(conv.in_channels, conv.out_channels, tiles)
                                     ? WinogradWeights::kKernels
                                     : WinogradWeights::kTransformed;
    const auto kernel = std::make_shared<WinogradConv>(conv.weight, conv.bias, conv.out_channels, conv.in_channels,
                                                       in[2], in[3], static_cast<int>(Block()), isa, tile, stride,
                                                       kept, g.winograd_scratch);
    if (pointwise) kernel->FusePointwise(pointwise->weight, pointwise->bias, pointwise->out_channels);
    Step step;
    std::vector<int64_t> channels;
    for (size_t i = 0; i < inputs.size(); ++i) {
      step.args[DNNL_ARG_MULTIPLE_SRC + static_cast<int>(i)] = inputs[i];
      channels.push_back(inputs[i].get_desc().dims()[1]);
    }
    if (residual) step.args[DNNL_ARG_SRC_2] = *residual;
    step.args[DNNL_ARG_DST] = out;
    const bool has_residual = residual != nullptr;
    step.own = [kernel, channels, has_residual, relu](const Args& args) {
      std::vector<const float*> x;
      for (size_t i = 0; i < channels.size(); ++i) {
        x.push_back(static_cast<const float*>(args.at(DNNL_ARG_MULTIPLE_SRC + static_cast<int>(i)).get_data_handle()));
      }
      const float* r = has_residual ? static_cast<const float*>(args.at(DNNL_ARG_SRC_2).get_data_handle()) : nullptr;
      kernel->Run(x, channels, r, static_cast<float*>(args.at(DNNL_ARG_DST).get_data_handle()), relu);
    };
    step.name = name;
    step.algorithm = std::string(stride == 2 ? "winograd_4x3s2:" : tile == 6 ? "winograd_6x3:" : "winograd_4x3:") +
                     VectorIsaName(isa) + " (own)";
    step.macs = static_cast<double>(conv.out_channels) * conv.in_channels * 9 * d[2] * d[3];
    return step;
  }

  // oneDNN convolutions: one per input on its slice of the weights, each after the first
  // accumulating into the output (after the residual, copied there first).
  std::vector<Step> OnednnConv(const std::string& name, const std::vector<memory>& inputs, const ConvLayer& conv,
                               bool relu, const memory* residual, const memory& out, bool winograd) const {
    const int64_t out_channels = conv.out_channels, k = conv.kernel, stride = conv.stride, pad = conv.padding;
    const memory::dims od = out.get_desc().dims();
    std::vector<Step> steps;
    if (residual) steps.push_back(MakeReorder(*residual, out, name + " (residual)"));
    int64_t offset = 0;
    for (size_t i = 0; i < inputs.size(); ++i) {
      const int64_t channels = inputs[i].get_desc().dims()[1];
      // This input's slice of the OIHW weights (a copy only when there are several inputs:
      // oneDNN cannot reorder a strided slice into every weights layout, Winograd's among them).
      std::vector<float> slice;
      float* part_data = const_cast<float*>(conv.weight.data());
      if (inputs.size() > 1) {
        slice.resize(out_channels * channels * k * k);
        for (int64_t o = 0; o < out_channels; ++o) {
          std::memcpy(slice.data() + o * channels * k * k,
                      conv.weight.data() + (o * conv.in_channels + offset) * k * k, channels * k * k * sizeof(float));
        }
        part_data = slice.data();
      }
      offset += channels;
      dnnl::post_ops ops;
      if (i > 0 || residual) ops.append_sum(1.f);
      if (relu && i + 1 == inputs.size()) ops.append_eltwise(1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);
      dnnl::primitive_attr attr = UserScratchpad();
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
          // Its transformed tiles take memory in proportion to the image: at full resolution
          // (16 channels at 384x1280) 131 MB for a convolution that direct does in ~3 ms.
          chosen = pd.scratchpad_desc().get_size() <= kWinogradScratchpadBudget;
        } catch (const dnnl::error&) {  // not on this CPU: direct
        }
      }
      if (!chosen) pd = describe(dnnl::algorithm::convolution_direct);
      memory weights_memory(pd.weights_desc(), g.engine);
      memory user({{out_channels, channels, k, k}, kF32, Tag::oihw}, g.engine, part_data);
      ReorderNow(user, weights_memory);  // before `slice` goes
      Args args = {{DNNL_ARG_SRC, inputs[i]}, {DNNL_ARG_WEIGHTS, weights_memory}, {DNNL_ARG_DST, out}};
      if (i == 0) {
        const memory b(bias_desc, g.engine);
        std::memcpy(b.get_data_handle(), conv.bias.data(), out_channels * sizeof(float));
        args[DNNL_ARG_BIAS] = b;
      }
      const double macs = static_cast<double>(out_channels) * channels * k * k * od[2] * od[3];
      steps.push_back(Make<dnnl::convolution_forward>(pd, std::move(args), name, macs));
    }
    return steps;
  }

  // The fastest of a few runs of `steps`, on scratch buffers: the activations are not placed yet.
  double Seconds(std::vector<Step>& steps) const {
    std::vector<std::unique_ptr<void, void (*)(void*)>> scratch;
    const auto buffer = [&](size_t bytes) {
      void* data = std::aligned_alloc(64, (bytes + 63) / 64 * 64);
      if (!data) throw std::bad_alloc();
      std::memset(data, 0, bytes);
      scratch.emplace_back(data, std::free);
      return data;
    };
    std::vector<memory> unplaced;
    std::vector<Step> runs = steps;  // with their scratchpads
    for (Step& step : runs) {
      for (auto& [arg, m] : step.args) {
        if (m.get_data_handle() == nullptr) {
          m.set_data_handle(buffer(m.get_desc().get_size()));
          unplaced.push_back(m);
        }
      }
      if (step.scratchpad.get_size() > 0) {
        step.args[DNNL_ARG_SCRATCHPAD] = memory(step.scratchpad, g.engine, buffer(step.scratchpad.get_size()));
      }
    }
    double best = 1e30;
    for (int run = 0; run < 4; ++run) {  // the first warms the caches and the kernel's buffers
      const auto start = std::chrono::steady_clock::now();
      for (const Step& step : runs) Execute(g, step);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (run > 0) best = std::min(best, seconds);
    }
    for (memory& m : unplaced) m.set_data_handle(DNNL_MEMORY_NONE);
    return best;
  }

  // conv + BatchNorm [+ ReLU] of an input of `in` channels.
  memory ConvBn(const memory& x, const std::string& conv, const std::string& bn, int64_t out,
                int64_t kernel, int64_t stride, bool relu, const memory* residual = nullptr) const {
    const int64_t in = x.get_desc().dims()[1];
    return Conv(conv, {x}, weights.Conv(conv, bn, out, in, kernel, stride, false), relu, residual);
  }

  memory MaxPool(const memory& x, int64_t k) const {
    const memory::dims d = x.get_desc().dims();
    const memory out = Activation(d[1], d[2] / k, d[3] / k);
    const dnnl::pooling_forward::desc desc(dnnl::prop_kind::forward_inference, dnnl::algorithm::pooling_max,
                                           x.get_desc(), out.get_desc(), {k, k}, {k, k}, {0, 0}, {0, 0});
    Add(Make<dnnl::pooling_forward>(dnnl::pooling_forward::primitive_desc(desc, UserScratchpad(), g.engine),
                                    {{DNNL_ARG_SRC, x}, {DNNL_ARG_DST, out}}, "max pooling"));
    return out;
  }

  // The neck's depthwise ConvTranspose2d (every IdaUp of MonoLSS upsamples by 2: kernel 4,
  // stride 2, padding 1, no bias).
  memory Upsample(const memory& x, const std::string& name) const {
    const memory::dims d = x.get_desc().dims();
    const memory out = Activation(d[1], 2 * d[2], 2 * d[3]);
    const dnnl::deconvolution_forward::desc desc(
        dnnl::prop_kind::forward_inference, dnnl::algorithm::deconvolution_direct, x.get_desc(),
        {{d[1], 1, 1, 4, 4}, kF32, Tag::any}, out.get_desc(), {2, 2}, {1, 1}, {1, 1});
    const dnnl::deconvolution_forward::primitive_desc pd(desc, UserScratchpad(), g.engine);
    std::vector<float> w = weights.Depthwise(name, d[1], 4);
    memory weights_memory(pd.weights_desc(), g.engine);
    memory user({{d[1], 1, 1, 4, 4}, kF32, Tag::goihw}, g.engine, w.data());
    ReorderNow(user, weights_memory);
    Add(Make<dnnl::deconvolution_forward>(pd, {{DNNL_ARG_SRC, x}, {DNNL_ARG_WEIGHTS, weights_memory}, {DNNL_ARG_DST, out}},
                                          name, 16.0 * d[1] * d[2] * d[3]));
    return out;
  }

  // BasicBlock: relu(bn2(conv2(relu(bn1(conv1(x))))) + residual).
  memory Block(const std::string& name, const memory& x, const memory& residual, int64_t out,
               int64_t stride) const {
    const memory mid = ConvBn(x, name + ".conv1", name + ".bn1", out, 3, stride, true);
    return ConvBn(mid, name + ".conv2", name + ".bn2", out, 3, 1, true, &residual);
  }

  // A DLA tree of 1 or 2 levels (two levels are a tree of trees), as its constructor and
  // forward in the official dla.py.
  memory Tree(const std::string& name, int levels, const memory& x, int64_t out, int64_t stride,
              bool level_root, int64_t root_dim, std::vector<memory> children = {}) const {
    const int64_t in = x.get_desc().dims()[1];
    if (root_dim == 0) root_dim = 2 * out;
    if (level_root) root_dim += in;
    const memory bottom = stride > 1 ? MaxPool(x, stride) : x;
    if (level_root) children.push_back(bottom);
    if (levels == 1) {
      const memory res = in != out ? ConvBn(bottom, name + ".project.0", name + ".project.1", out, 1, 1, false) : bottom;
      const memory x1 = Block(name + ".tree1", x, res, out, stride);
      const memory x2 = Block(name + ".tree2", x1, x1, out, 1);
      std::vector<memory> inputs = {x2, x1};
      inputs.insert(inputs.end(), children.begin(), children.end());
      return Conv(name + ".root.conv", inputs, weights.Conv(name + ".root.conv", name + ".root.bn", out, root_dim, 1, 1, false), true);
    }
    if (in != out) {  // a two-level tree's own projection: in the checkpoint, never run
      weights.Conv(name + ".project.0", name + ".project.1", out, in, 1, 1, false);
    }
    const memory x1 = Tree(name + ".tree1", levels - 1, x, out, stride, false, 0);
    children.push_back(x1);
    return Tree(name + ".tree2", levels - 1, x1, out, 1, false, root_dim + out, children);
  }

  // DLA-34: levels [1,1,1,2,2,1], channels [16,32,64,128,256,512]; the outputs of levels 0..5.
  std::vector<memory> Backbone(const memory& image) const {
    std::vector<memory> levels;
    memory x = ConvBn(image, "backbone.base_layer.0", "backbone.base_layer.1", 16, 7, 1, true);
    levels.push_back(x = ConvBn(x, "backbone.level0.0", "backbone.level0.1", 16, 3, 1, true));
    levels.push_back(x = ConvBn(x, "backbone.level1.0", "backbone.level1.1", 32, 3, 2, true));
    levels.push_back(x = Tree("backbone.level2", 1, x, 64, 2, false, 0));
    levels.push_back(x = Tree("backbone.level3", 2, x, 128, 2, true, 0));
    levels.push_back(x = Tree("backbone.level4", 2, x, 256, 2, true, 0));
    levels.push_back(Tree("backbone.level5", 1, x, 512, 2, true, 0));
    return levels;
  }

  // DLAUp over levels 2..5 (channels [64,128,256,512]): IdaUp i fuses the last i + 2 layers
  // left to right into the channels of layer n - i - 2 (3x3 projection, upsampling, 3x3 node).
  memory Neck(std::vector<memory> layers) const {
    const int n = static_cast<int>(layers.size());
    for (int i = 0; i < n - 1; ++i) {
      const int first = n - i - 2;
      const int64_t channels = layers[first].get_desc().dims()[1];
      const std::string ida = "feat_up.ida_" + std::to_string(i);
      for (int j = first + 1; j < n; ++j) {
        const std::string m = std::to_string(j - first);
        const memory projected = ConvBn(layers[j], ida + ".proj_" + m + ".conv", ida + ".proj_" + m + ".bn", channels, 3, 1, true);
        const memory upsampled = Upsample(projected, ida + ".up_" + m);
        layers[j] = Conv(ida + ".node_" + m + ".conv", {layers[j - 1], upsampled},
                         weights.Conv(ida + ".node_" + m + ".conv", ida + ".node_" + m + ".bn", channels, 2 * channels, 3, 1, false),
                         true);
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
    // Steps run one after another: one scratchpad buffer, as large as the largest, serves all.
    size_t scratch_bytes = 0;
    for (const Step& step : g.steps) scratch_bytes = std::max(scratch_bytes, step.scratchpad.get_size());
    if (scratch_bytes == 0) return;
    void* scratch = std::aligned_alloc(64, (scratch_bytes + 63) / 64 * 64);
    if (!scratch) throw std::bad_alloc();
    g.buffers.emplace_back(scratch, std::free);
    for (Step& step : g.steps) {
      if (step.scratchpad.get_size() > 0) step.args[DNNL_ARG_SCRATCHPAD] = memory(step.scratchpad, g.engine, scratch);
    }
  }

  // The caller's NCHW array behind the returned memory receives `from`.
  memory Output(const memory& from) const {
    memory user({from.get_desc().dims(), kF32, Tag::nchw}, g.engine, DNNL_MEMORY_NONE);
    Add(MakeReorder(from, user, "output"));
    return user;
  }
};

}  // namespace

DenseGraph::DenseGraph(NetworkWeights& weights, int64_t height, int64_t width, const GraphOptions& options)
    : graph_(std::make_unique<Graph>()) {
  Graph& g = *graph_;
  const Builder b{g, weights, options};
  g.input = memory({{1, 3, height, width}, kF32, Tag::nchw}, g.engine, DNNL_MEMORY_NONE);
  const std::vector<memory> levels = b.Backbone(g.input);
  const memory feature = b.Neck(std::vector<memory>(levels.begin() + 2, levels.end()));
  const ConvLayer hidden = weights.Conv("heatmap.0", "", 256, 64, 3, 1, true);
  const memory heat =
      b.ConvThenPointwise("heatmap.0", feature, hidden, "heatmap.2", weights.Conv("heatmap.2", "", 3, 256, 1, 1, true));
  g.level5 = b.Output(levels[5]);
  g.feature = b.Output(feature);
  g.heatmap = b.Output(heat);
  b.PlaceActivations();
  // The outputs' arrays, allocated once: each run fills them (a new 9 MB a run, zeroed on one
  // thread, took ~0.4 ms of it).
  const auto numel = [](const memory& m) {
    const memory::dims d = m.get_desc().dims();
    return static_cast<size_t>(d[0] * d[1] * d[2] * d[3]);
  };
  g.maps.level5.resize(numel(g.level5));
  g.maps.feature.resize(numel(g.feature));
  g.maps.heatmap.resize(numel(g.heatmap));
  const memory::dims fd = g.feature.get_desc().dims();
  g.maps.height = fd[2], g.maps.width = fd[3];
  g.level5.set_data_handle(g.maps.level5.data());
  g.feature.set_data_handle(g.maps.feature.data());
  g.heatmap.set_data_handle(g.maps.heatmap.data());
}

DenseGraph::~DenseGraph() = default;

const DenseMaps& DenseGraph::Run(const float* image) {
  Graph& g = *graph_;
  g.input.set_data_handle(const_cast<float*>(image));
  for (const Graph::Step& step : g.steps) Execute(g, step);
  return g.maps;
}

std::vector<StepProfile> DenseGraph::Profile(const float* image) {
  Run(image);
  std::vector<StepProfile> profile;
  for (const Graph::Step& step : graph_->steps) {
    const auto start = std::chrono::steady_clock::now();
    Execute(*graph_, step);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    profile.push_back({step.name, step.algorithm, step.macs, ms});
  }
  return profile;
}

}  // namespace monolss::detect
