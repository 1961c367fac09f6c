#include "monolss/nn/detect/internal/winograd.h"

#include <omp.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "monolss/nn/detect/internal/winograd_chunk.h"

namespace monolss::detect {
namespace {

// G of F(4x4,3x3) (Lavin and Gray's points 0, +-1, +-2, infinity) and of F(6x6,3x3) (0, +-1,
// +-1/2, +-2, infinity): a 3x3 kernel g becomes the n x n G g G^T. Their inverse factors are
// those of the input and output transforms in winograd_kernels.inc.
constexpr double kG4[6][3] = {{1.0 / 4, 0, 0},
                              {-1.0 / 6, -1.0 / 6, -1.0 / 6},
                              {-1.0 / 6, 1.0 / 6, -1.0 / 6},
                              {1.0 / 24, 1.0 / 12, 1.0 / 6},
                              {1.0 / 24, -1.0 / 12, 1.0 / 6},
                              {0, 0, 1}};
constexpr double kG6[8][3] = {{1, 0, 0},
                              {-2.0 / 9, -2.0 / 9, -2.0 / 9},
                              {-2.0 / 9, 2.0 / 9, -2.0 / 9},
                              {32.0 / 45, 16.0 / 45, 8.0 / 45},
                              {32.0 / 45, -16.0 / 45, 8.0 / 45},
                              {1.0 / 90, 1.0 / 45, 2.0 / 45},
                              {1.0 / 90, -1.0 / 45, 2.0 / 45},
                              {0, 0, 1}};
// G of F(4,2) (points 0, +-1, 2, infinity), along the 2-tap directions of a stride-2 kernel.
constexpr double kG2[5][2] = {{1.0 / 2, 0}, {-1.0 / 2, -1.0 / 2}, {-1.0 / 6, 1.0 / 6}, {1.0 / 6, 1.0 / 3}, {0, 1}};

// How a convolution is split into chunks, each one thread's at a time: tiles per chunk, slices
// of the output channels, and output channels per pass within a chunk.
struct Split {
  int64_t tiles_per_chunk, chunks, slices, out_per_slice, pass_channels;
};

// The floats of a chunk's scratch that the L2 cache of the core working on it holds (~512 KB).
constexpr int64_t kL2Floats = int64_t{1} << 17;

// The most floats of transformed tiles that all threads together hold for a layer run as one
// chunk split by output channels (SplitOf).
constexpr int64_t kOneChunkFloats = int64_t{1} << 22;

// Tiles per chunk: as many as fit kL2Floats with `per_tile` floats each, at least `fewest` and
// at most 240, a multiple of 12 and no more than the layer has.
int64_t TilesPerChunk(int64_t tiles, int64_t per_tile, int64_t fewest) {
  int64_t n = std::clamp<int64_t>(kL2Floats / per_tile, fewest, 240);
  n = std::min(n, (tiles + 11) / 12 * 12);
  return (n + 11) / 12 * 12;
}

// A chunk's transformed tiles and the products of one pass stay within the L2 cache, so that
// more tiles share each weight read from memory. Passes of 64 output channels, where the
// transformed tiles alone fit L2: they are read once per pass (measured on an AVX2 Zen 3 against
// a single pass: 12 % faster at 256 -> 256 channels, 3 % slower at 512 -> 512, where they do
// not fit). At least 12 tiles, and where the weights reach 256 KB per point (256 x 256
// channels) at least 48, so that each weight read serves enough tiles (12 tiles 19 ms, 48
// tiles 10 ms for 512 -> 512 at 12 x 40; with 48 from 256 KB instead of 1 MB the 256-channel
// layers at 24 x 80 took 2.0 against 2.5 ms on an AVX-512 Zen 5, the same on its AVX2 path).
// A layer of a few chunks gets a multiple of the threads, so that none waits on a last chunk
// alone (120 tiles in 4 chunks of 30, not 3 of 48). Layers of one chunk (the deepest, 30 tiles)
// are split by output channels instead (`may_slice`), each thread then reading half of the
// weights. So is a layer of such weights with at most 128 tiles and 256 input channels
// (backbone level 4: 120 tiles, 256 -> 256), in passes of 64: each weight is read once, where
// 4 chunks of 30 tiles read it 4 times (on an AVX-512 Zen 5 1.9 against 2.1 ms; the same on its
// AVX2 path, where the products bound it). Its tiles do not fit L2, but the weights were the
// larger stream. Every thread then holds all the layer's transformed tiles, so the rule stops
// where those copies would pass 16 MB together (measured with 2 threads; level 4 with 4 or more
// threads keeps its chunks). With 512 input channels (ida_0's node) the same took 11 MB of
// scratch per thread for no gain.
Split SplitOf(int64_t tiles, int points, int64_t in_channels, int64_t out_channels, int threads, bool may_slice) {
  const int64_t fewest = in_channels * out_channels >= (1 << 16) ? 48 : 12;
  int64_t pass = std::min<int64_t>(out_channels, 64);
  int64_t n = TilesPerChunk(tiles, points * (in_channels + pass), fewest);
  if (points * n * in_channels > kL2Floats) {
    pass = out_channels;
    n = TilesPerChunk(tiles, points * (in_channels + pass), fewest);
  }
  Split split{n, (tiles + n - 1) / n, 1, out_channels, pass};
  const bool one_chunk = fewest == 48 && tiles <= 128 && in_channels <= 256 &&
                         threads * tiles * in_channels * points <= kOneChunkFloats;
  if (one_chunk) split = {tiles, 1, 1, out_channels, 64};
  if (split.chunks > 1 && split.chunks < 4 * threads && split.chunks % threads != 0) {  // even out the threads
    const int64_t chunks = (split.chunks + threads - 1) / threads * threads;
    split.tiles_per_chunk = ((tiles + chunks - 1) / chunks + 5) / 6 * 6;
    split.chunks = (tiles + split.tiles_per_chunk - 1) / split.tiles_per_chunk;
  }
  while (may_slice && split.chunks * split.slices < threads && split.out_per_slice % 32 == 0) {
    split.slices *= 2;
    split.out_per_slice /= 2;
  }
  split.pass_channels = std::min(split.pass_channels, split.out_per_slice);
  return split;
}

// Floats from one point of a chunk's scratch to the next: `per_point` rounded up to an odd
// number of cache lines. The kernels touch all points of a tile at once; with an even number
// of lines between them they fall into a few sets of the L1 cache and evict each other (3 KB
// apart: 4 of its 64 sets).
int64_t PointStride(int64_t per_point) {
  const int64_t lines = (per_point + 15) / 16;
  return (lines % 2 == 0 ? lines + 1 : lines) * 16;
}

}  // namespace

bool WinogradRuns(int64_t out_channels, const std::vector<int64_t>& in_channels_of, int block) {
  bool runs = (block == 8 || block == 16) && out_channels % 16 == 0 && !in_channels_of.empty();
  for (const int64_t c : in_channels_of) runs &= c > 0 && c % 16 == 0 && c % block == 0;
  return runs;
}

WinogradConv::WinogradConv(const std::vector<float>& weight, const std::vector<float>& bias, int64_t out_channels,
                           int64_t in_channels, int64_t height, int64_t width, int block, VectorIsa isa,
                           int output_tile, int stride, WinogradWeights kept,
                           std::shared_ptr<WinogradScratch> scratch)
    : out_channels_(out_channels),
      in_channels_(in_channels),
      in_height_(height),
      in_width_(width),
      height_(stride == 2 ? (height - 1) / 2 + 1 : height),  // any other stride is refused below
      width_(stride == 2 ? (width - 1) / 2 + 1 : width),
      block_(block),
      isa_(isa),
      output_tile_(output_tile),
      stride_(stride),
      kept_(kept),
      bias_(bias),
      scratch_(std::move(scratch)) {
  const int lanes = VectorLanes(isa);
  if (!WinogradRuns(out_channels, {in_channels}, block) || block % lanes != 0 || height < 1 || width < 1 ||
      (output_tile != 4 && output_tile != 6) || (stride != 1 && stride != 2) || (stride == 2 && output_tile != 4) ||
      (stride == 2 && kept == WinogradWeights::kKernels)) {
    throw std::invalid_argument("WinogradConv: unsupported shape or layout");
  }
  if (!CpuRuns(isa)) throw std::invalid_argument(std::string("WinogradConv: this CPU has no ") + VectorIsaName(isa));
  if (weight.size() != static_cast<size_t>(out_channels * in_channels * 9) ||
      bias.size() != static_cast<size_t>(out_channels)) {
    throw std::invalid_argument("WinogradConv: weights of the wrong size");
  }
  const int64_t panels = out_channels / 16;
  if (kept == WinogradWeights::kKernels) {  // [out/16][in][tap][16], each tap's 16 channels a vector
    weights_.resize(out_channels * in_channels * 9);
    for (int64_t o = 0; o < out_channels; ++o) {
      for (int64_t c = 0; c < in_channels; ++c) {
        for (int t = 0; t < 9; ++t) {
          weights_[((o / 16 * in_channels + c) * 9 + t) * 16 + o % 16] = weight[(o * in_channels + c) * 9 + t];
        }
      }
    }
    return;
  }
  // Point (or matrix, at stride 2) p's weight of (o, c).
  const auto weight_at = [&](int p, int64_t o, int64_t c) -> float& {
    return weights_[((p * panels + o / 16) * in_channels + c) * 16 + o % 16];
  };
  if (stride == 2) {  // the matrices in the order of S2::Matrix in winograd_kernels.inc
    weights_.resize(kStrideTwoMatrices * out_channels * in_channels);
    for (int64_t o = 0; o < out_channels; ++o) {
      for (int64_t c = 0; c < in_channels; ++c) {
        const float* g = weight.data() + (o * in_channels + c) * 9;  // g[a * 3 + b]
        for (int u = 0; u < 5; ++u) {  // the corner taps: G [g00 g02; g20 g22] G^T
          for (int v = 0; v < 5; ++v) {
            double x = 0;
            for (int a = 0; a < 2; ++a) {
              for (int b = 0; b < 2; ++b) x += kG2[u][a] * kG2[v][b] * g[a * 6 + b * 2];
            }
            weight_at(u * 5 + v, o, c) = static_cast<float>(x);
          }
        }
        for (int u = 0; u < 5; ++u) {  // the middle column G [g01 g21], the middle row [g10 g12] G^T
          weight_at(25 + u, o, c) = static_cast<float>(kG2[u][0] * g[1] + kG2[u][1] * g[7]);
          weight_at(30 + u, o, c) = static_cast<float>(kG2[u][0] * g[3] + kG2[u][1] * g[5]);
        }
        weight_at(35, o, c) = g[4];
      }
    }
    return;
  }
  const int n = output_tile + 2;
  const double(*g_of)[3] = output_tile == 6 ? kG6 : kG4;
  weights_.resize(n * n * out_channels * in_channels);
  for (int64_t o = 0; o < out_channels; ++o) {
    for (int64_t c = 0; c < in_channels; ++c) {
      const float* g = weight.data() + (o * in_channels + c) * 9;
      double gg[8][3];  // G g
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < 3; ++j) gg[i][j] = g_of[i][0] * g[j] + g_of[i][1] * g[3 + j] + g_of[i][2] * g[6 + j];
      }
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const double u = gg[i][0] * g_of[j][0] + gg[i][1] * g_of[j][1] + gg[i][2] * g_of[j][2];
          weight_at(i * n + j, o, c) = static_cast<float>(u);
        }
      }
    }
  }
}

void WinogradConv::FusePointwise(const std::vector<float>& weight, const std::vector<float>& bias, int64_t channels) {
  if (channels < 1 || channels > block_ || weight.size() != static_cast<size_t>(channels * out_channels_) ||
      bias.size() != static_cast<size_t>(channels)) {
    throw std::invalid_argument("WinogradConv: a 1x1 convolution it cannot fuse");
  }
  head_weights_ = weight;
  head_bias_ = bias;
}

void WinogradConv::Run(const std::vector<const float*>& inputs, const std::vector<int64_t>& in_channels_of,
                       const float* residual, float* out, bool relu, int64_t rows) {
  int64_t total = 0;
  for (const int64_t c : in_channels_of) total += c;
  if (total != in_channels_ || inputs.size() != in_channels_of.size() ||
      !WinogradRuns(out_channels_, in_channels_of, block_) || rows < 0 || (rows > 0 && stride_ != 1)) {
    throw std::invalid_argument("WinogradConv: inputs do not match the weights");
  }
  const int64_t height = rows > 0 ? rows : height_, in_height = rows > 0 ? rows : in_height_;
  const int m = output_tile_, points = stride_ == 2 ? kStrideTwoPoints : (m + 2) * (m + 2);
  const int64_t tiles_wide = (width_ + m - 1) / m, tiles = (height + m - 1) / m * tiles_wide;
  const int threads = omp_get_max_threads();
  // A fused 1x1 sums over all output channels: one slice, whose chunk adds them up alone.
  const int64_t heads = static_cast<int64_t>(head_bias_.size());
  const Split split = SplitOf(tiles, points, in_channels_, out_channels_, threads, heads == 0);
  const int64_t transformed_stride = PointStride(split.tiles_per_chunk * in_channels_);
  const int64_t products_stride = PointStride(split.tiles_per_chunk * split.pass_channels);
  const size_t head_floats = split.tiles_per_chunk * m * m * heads * VectorLanes(isa_);
  // With the kernels kept, one block of them transformed (winograd_chunk.h).
  const size_t weight_block_floats =
      kept_ == WinogradWeights::kKernels ? points * WeightBlockPointStep(kWeightBlockPanels, kWeightBlockChannels)
                                         : 0;
  const size_t scratch_floats = points * (transformed_stride + products_stride) + head_floats + weight_block_floats;
  WinogradScratch& scratch_of = *scratch_;
  if (scratch_of.size() < static_cast<size_t>(threads)) scratch_of.resize(threads);
  for (auto& s : scratch_of) s.resize(std::max(s.size(), scratch_floats));
  void (*kernel)(const WinogradChunk&) =
      ForVectorIsa(isa_, RunWinogradChunkPortable, RunWinogradChunkAvx2, RunWinogradChunkAvx512);
  WinogradChunk base{};
  base.height = height, base.width = width_, base.tiles_wide = tiles_wide, base.block = block_;
  base.in_height = in_height, base.in_width = in_width_;
  base.output_tile = m, base.stride = stride_;
  base.num_inputs = static_cast<int>(inputs.size());
  base.inputs = inputs.data(), base.input_channels = in_channels_of.data();
  base.in_channels = in_channels_, base.out_channels = out_channels_;
  base.weights = weights_.data(), base.kernels_kept = kept_ == WinogradWeights::kKernels;
  base.bias = bias_.data(), base.residual = residual, base.out = out;
  base.relu = relu;
  base.heads = static_cast<int>(heads), base.head_weights = head_weights_.data(), base.head_bias = head_bias_.data();
  base.transformed_stride = transformed_stride, base.products_stride = products_stride;
  base.num_out = split.out_per_slice;
  base.pass_channels = split.pass_channels;
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t item = 0; item < split.chunks * split.slices; ++item) {
    WinogradChunk c = base;
    c.first_tile = item / split.slices * split.tiles_per_chunk;
    c.num_tiles = std::min(split.tiles_per_chunk, tiles - c.first_tile);
    c.first_out = item % split.slices * split.out_per_slice;
    float* scratch = scratch_of[omp_get_thread_num()].data();
    c.transformed = scratch;
    c.products = scratch + points * transformed_stride;
    c.head_sums = c.products + points * products_stride;
    c.weight_block = c.head_sums + head_floats;
    kernel(c);
  }
}

}  // namespace monolss::detect
