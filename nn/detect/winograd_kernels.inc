// The Winograd F(4x4,3x3) kernels of one chunk (winograd_chunk.h), written once for any vector
// width. Included inside a namespace of its own by each instruction-set translation unit, after
// it has defined
//   struct Simd { using V; static constexpr int L; Load, Store, Zero, Set1, Add, Sub, Max,
//                 Fma(a, b, c) = a * b + c };
//   constexpr int kRows;  // rows of the matrix-product register block
// It includes nothing and calls nothing outside it, so that no function compiled for one
// instruction set can be linked into another's place.

using V = Simd::V;
constexpr int L = Simd::L;

// B^T x for one column (or row) of a 6x6 input tile.
inline void InputColumn(const V x[6], V y[6]) {
  const V four = Simd::Set1(4.f), minus_four = Simd::Set1(-4.f), minus_five = Simd::Set1(-5.f);
  const V two = Simd::Set1(2.f);
  y[0] = Simd::Fma(four, x[0], Simd::Fma(minus_five, x[2], x[4]));
  y[1] = Simd::Fma(minus_four, Simd::Add(x[1], x[2]), Simd::Add(x[3], x[4]));
  y[2] = Simd::Fma(four, Simd::Sub(x[1], x[2]), Simd::Sub(x[4], x[3]));
  y[3] = Simd::Fma(two, Simd::Sub(x[3], x[1]), Simd::Sub(x[4], x[2]));
  y[4] = Simd::Fma(two, Simd::Sub(x[1], x[3]), Simd::Sub(x[4], x[2]));
  y[5] = Simd::Fma(four, x[1], Simd::Fma(minus_five, x[3], x[5]));
}

// A^T x: the 4 outputs of one column (or row) of a 6x6 product tile.
inline void OutputColumn(const V x[6], V y[4]) {
  const V s12 = Simd::Add(x[1], x[2]), d12 = Simd::Sub(x[1], x[2]);
  const V s34 = Simd::Add(x[3], x[4]), d34 = Simd::Sub(x[3], x[4]);
  y[0] = Simd::Add(Simd::Add(x[0], s12), s34);
  y[1] = Simd::Fma(Simd::Set1(2.f), d34, d12);
  y[2] = Simd::Fma(Simd::Set1(4.f), s34, s12);
  y[3] = Simd::Add(Simd::Fma(Simd::Set1(8.f), d34, d12), x[5]);
}

// One 6x6 tile at (top, left) of L channels (`plane` points at the first, a position's L values
// at plane + (h * width + w) * block), zero outside the image, into
// dst[point * point_stride]. Column by column, then row by row through a small buffer in L1:
// with the whole tile in variables, the compiler spills most of it (3x slower).
inline void TransformInputTile(const WinogradChunk& c, const float* plane, int64_t top, int64_t left, float* dst,
                               int64_t point_stride) {
  alignas(64) float half[36 * L];  // B^T d
  const int64_t row_step = c.width * c.block;
  if (top >= 0 && left >= 0 && top + 6 <= c.height && left + 6 <= c.width) {  // most tiles
    const float* corner = plane + top * row_step + left * c.block;
    for (int j = 0; j < 6; ++j) {
      V x[6], y[6];
      for (int i = 0; i < 6; ++i) x[i] = Simd::Load(corner + i * row_step + j * c.block);
      InputColumn(x, y);
      for (int i = 0; i < 6; ++i) Simd::Store(half + (i * 6 + j) * L, y[i]);
    }
  } else {
    for (int j = 0; j < 6; ++j) {
      const int64_t w = left + j;
      V x[6], y[6];
      for (int i = 0; i < 6; ++i) {
        const int64_t h = top + i;
        x[i] = h >= 0 && h < c.height && w >= 0 && w < c.width ? Simd::Load(plane + h * row_step + w * c.block)
                                                                : Simd::Zero();
      }
      InputColumn(x, y);
      for (int i = 0; i < 6; ++i) Simd::Store(half + (i * 6 + j) * L, y[i]);
    }
  }
  for (int i = 0; i < 6; ++i) {
    V x[6], y[6];
    for (int j = 0; j < 6; ++j) x[j] = Simd::Load(half + (i * 6 + j) * L);
    InputColumn(x, y);
    for (int j = 0; j < 6; ++j) Simd::Store(dst + (i * 6 + j) * point_stride, y[j]);
  }
}

// One tile's L output channels from `src` (src[point * point_stride]): the 4x4 outputs plus
// bias and residual, ReLU, stored where they lie inside the image.
inline void TransformOutputTile(const WinogradChunk& c, const float* src, int64_t point_stride, int64_t top,
                                int64_t left, int64_t plane_offset, V bias) {
  alignas(64) float half[24 * L];  // A^T m
  for (int j = 0; j < 6; ++j) {
    V x[6], y[4];
    for (int i = 0; i < 6; ++i) x[i] = Simd::Load(src + (i * 6 + j) * point_stride);
    OutputColumn(x, y);
    for (int i = 0; i < 4; ++i) Simd::Store(half + (i * 6 + j) * L, y[i]);
  }
  for (int i = 0; i < 4; ++i) {
    const int64_t h = top + i;
    if (h >= c.height) break;
    V x[6], y[4];
    for (int j = 0; j < 6; ++j) x[j] = Simd::Load(half + (i * 6 + j) * L);
    OutputColumn(x, y);
    for (int j = 0; j < 4; ++j) {
      const int64_t w = left + j;
      if (w >= c.width) break;
      const int64_t at = plane_offset + (h * c.width + w) * c.block;
      V v = Simd::Add(y[j], bias);
      if (c.residual) v = Simd::Add(v, Simd::Load(c.residual + at));
      if (c.relu) v = Simd::Max(v, Simd::Zero());
      Simd::Store(c.out + at, v);
    }
  }
}

// products[rows x 16] = transformed[rows x in] x panel[in x 16]; `rows` <= kRows (the rows past
// it repeat the last one and are not stored).
inline void MultiplyBlock(const float* transformed, int64_t in_channels, int rows, const float* panel,
                          float* products, int64_t out_channels) {
  constexpr int kVectors = 16 / L;
  V acc[kRows][kVectors];
  const float* row[kRows];
  for (int r = 0; r < kRows; ++r) {
    row[r] = transformed + (r < rows ? r : rows - 1) * in_channels;
    for (int v = 0; v < kVectors; ++v) acc[r][v] = Simd::Zero();
  }
  for (int64_t k = 0; k < in_channels; ++k) {
    V b[kVectors];
    for (int v = 0; v < kVectors; ++v) b[v] = Simd::Load(panel + k * 16 + v * L);
    for (int r = 0; r < kRows; ++r) {
      const V a = Simd::Set1(row[r][k]);
      for (int v = 0; v < kVectors; ++v) acc[r][v] = Simd::Fma(a, b[v], acc[r][v]);
    }
  }
  for (int r = 0; r < rows; ++r) {
    for (int v = 0; v < kVectors; ++v) Simd::Store(products + r * out_channels + v * L, acc[r][v]);
  }
}

inline void RunChunk(const WinogradChunk& c) {
  const int64_t nt = c.num_tiles, plane = c.height * c.width * c.block;
  // 1. Every input channel's tiles, the inputs side by side: transformed[point][tile][channel].
  // Channel group by channel group, as the output transform below.
  int64_t first_channel = 0;
  for (int i = 0; i < c.num_inputs; ++i) {
    for (int64_t ch = 0; ch < c.input_channels[i]; ch += L) {
      const float* at = c.inputs[i] + ch / c.block * plane + ch % c.block;
      for (int64_t t = 0; t < nt; ++t) {
        const int64_t tile = c.first_tile + t, top = tile / c.tiles_wide * 4 - 1, left = tile % c.tiles_wide * 4 - 1;
        TransformInputTile(c, at, top, left, c.transformed + t * c.in_channels + first_channel + ch,
                           c.transformed_stride);
      }
    }
    first_channel += c.input_channels[i];
  }
  // 2. One product per point: products[point] = transformed[point] x weights[point].
  const int64_t panels = c.out_channels / 16;
  for (int p = 0; p < 36; ++p) {
    const float* a = c.transformed + p * c.transformed_stride;
    float* m = c.products + p * c.products_stride;
    for (int64_t panel = c.first_out / 16; panel < (c.first_out + c.num_out) / 16; ++panel) {
      const float* b = c.weights + (p * panels + panel) * c.in_channels * 16;
      for (int64_t t = 0; t < nt; t += kRows) {
        const int rows = static_cast<int>(nt - t < kRows ? nt - t : kRows);
        MultiplyBlock(a + t * c.in_channels, c.in_channels, rows, b, m + t * c.out_channels + panel * 16,
                      c.out_channels);
      }
    }
  }
  // 3. Back to 4x4 output tiles, channel group by channel group (the tiles of a chunk lie side
  // by side in a row: each group's stores then stay within a few pages).
  for (int64_t k = c.first_out; k < c.first_out + c.num_out; k += L) {
    const V bias = Simd::Load(c.bias + k);
    for (int64_t t = 0; t < nt; ++t) {
      const int64_t tile = c.first_tile + t, top = tile / c.tiles_wide * 4, left = tile % c.tiles_wide * 4;
      TransformOutputTile(c, c.products + t * c.out_channels + k, c.products_stride, top, left,
                          k / c.block * plane + k % c.block, bias);
    }
  }
}
