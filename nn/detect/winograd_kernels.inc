// The Winograd F(4x4,3x3) and F(6x6,3x3) kernels of one chunk (winograd_chunk.h), written once
// for any vector width. Included inside a namespace of its own by each instruction-set
// translation unit, after it has defined
//   struct Simd { using V; static constexpr int L; Load, Store, Zero, Set1, Add, Sub, Mul, Max,
//                 Fma(a, b, c) = a * b + c };
//   constexpr int kRows;    // rows of the matrix-product register block
//   constexpr int kPanels;  // its columns, in panels of 16 output channels
//   constexpr bool kTotalsInRegisters;  // whether the block's totals fit in registers too
//   constexpr int kKernelBlockChannels;  // input channels per block of kept kernels transformed
//                                        // at once (WinogradWeights::kKernels; at most
//                                        // kWeightBlockChannels)
// It includes nothing and calls nothing outside it, so that no function compiled for one
// instruction set can be linked into another's place.

using V = Simd::V;
constexpr int L = Simd::L;

// The two tile sizes, F(4x4,3x3) and F(6x6,3x3): kOut x kOut outputs from a kIn x kIn input
// tile, kIn = kOut + 2. Their points: 0, +-1, +-2, infinity; 0, +-1, +-1/2, +-2, infinity.
struct F4 {
  static constexpr int kOut = 4, kIn = 6, kStride = 1, kPoints = kIn * kIn;
  static int Matrix(int point) { return point; }  // the weights of each point
  // B^T x for one column (or row) of an input tile.
  static void InputColumn(const V x[kIn], V y[kIn]) {
    const V four = Simd::Set1(4.f), minus_four = Simd::Set1(-4.f), minus_five = Simd::Set1(-5.f);
    const V two = Simd::Set1(2.f);
    y[0] = Simd::Fma(four, x[0], Simd::Fma(minus_five, x[2], x[4]));
    y[1] = Simd::Fma(minus_four, Simd::Add(x[1], x[2]), Simd::Add(x[3], x[4]));
    y[2] = Simd::Fma(four, Simd::Sub(x[1], x[2]), Simd::Sub(x[4], x[3]));
    y[3] = Simd::Fma(two, Simd::Sub(x[3], x[1]), Simd::Sub(x[4], x[2]));
    y[4] = Simd::Fma(two, Simd::Sub(x[1], x[3]), Simd::Sub(x[4], x[2]));
    y[5] = Simd::Fma(four, x[1], Simd::Fma(minus_five, x[3], x[5]));
  }
  // G x: the points of one column (or row) of a 3x3 kernel (WinogradWeights::kKernels; the
  // same G as winograd.cc's kG4, in float).
  static void WeightColumn(const V x[3], V y[kIn]) {
    const V sum = Simd::Add(x[0], x[2]), sixth = Simd::Set1(-1.f / 6);
    const V p = Simd::Fma(Simd::Set1(1.f / 24), x[0], Simd::Mul(Simd::Set1(1.f / 6), x[2]));
    const V q = Simd::Mul(Simd::Set1(1.f / 12), x[1]);
    y[0] = Simd::Mul(Simd::Set1(0.25f), x[0]);
    y[1] = Simd::Mul(sixth, Simd::Add(sum, x[1]));
    y[2] = Simd::Mul(sixth, Simd::Sub(sum, x[1]));
    y[3] = Simd::Add(p, q);
    y[4] = Simd::Sub(p, q);
    y[5] = x[2];
  }
  // A^T x: the outputs of one column (or row) of a product tile.
  static void OutputColumn(const V x[kIn], V y[kOut]) {
    const V s12 = Simd::Add(x[1], x[2]), d12 = Simd::Sub(x[1], x[2]);
    const V s34 = Simd::Add(x[3], x[4]), d34 = Simd::Sub(x[3], x[4]);
    y[0] = Simd::Add(Simd::Add(x[0], s12), s34);
    y[1] = Simd::Fma(Simd::Set1(2.f), d34, d12);
    y[2] = Simd::Fma(Simd::Set1(4.f), s34, s12);
    y[3] = Simd::Add(Simd::Fma(Simd::Set1(8.f), d34, d12), x[5]);
  }
};

struct F6 {
  static constexpr int kOut = 6, kIn = 8, kStride = 1, kPoints = kIn * kIn;
  static int Matrix(int point) { return point; }
  // B^T x. Its rows pair up by the points +-a: y = p + q and p - q.
  static void InputColumn(const V x[kIn], V y[kIn]) {
    const V c21 = Simd::Set1(5.25f), c17 = Simd::Set1(-4.25f);
    y[0] = Simd::Fma(c21, Simd::Sub(x[4], x[2]), Simd::Sub(x[0], x[6]));
    y[7] = Simd::Fma(c21, Simd::Sub(x[3], x[5]), Simd::Sub(x[7], x[1]));
    const V p1 = Simd::Fma(c17, x[4], Simd::Add(x[2], x[6]));  // points +-1
    const V q1 = Simd::Fma(c17, x[3], Simd::Add(x[1], x[5]));
    y[1] = Simd::Add(p1, q1);
    y[2] = Simd::Sub(p1, q1);
    const V p2 = Simd::Fma(Simd::Set1(4.f), x[2], Simd::Fma(Simd::Set1(-5.f), x[4], x[6]));  // +-1/2
    const V q2 =
        Simd::Fma(Simd::Set1(2.f), x[1], Simd::Fma(Simd::Set1(-2.5f), x[3], Simd::Mul(Simd::Set1(0.5f), x[5])));
    y[3] = Simd::Add(p2, q2);
    y[4] = Simd::Sub(p2, q2);
    const V p3 = Simd::Fma(Simd::Set1(0.25f), x[2], Simd::Fma(Simd::Set1(-1.25f), x[4], x[6]));  // +-2
    const V q3 =
        Simd::Fma(Simd::Set1(0.5f), x[1], Simd::Fma(Simd::Set1(-2.5f), x[3], Simd::Mul(Simd::Set1(2.f), x[5])));
    y[5] = Simd::Add(p3, q3);
    y[6] = Simd::Sub(p3, q3);
  }
  // G x (winograd.cc's kG6, in float).
  static void WeightColumn(const V x[3], V y[kIn]) {
    const V sum = Simd::Add(x[0], x[2]), ninths = Simd::Set1(-2.f / 9);
    const V p2 = Simd::Fma(Simd::Set1(32.f / 45), x[0], Simd::Mul(Simd::Set1(8.f / 45), x[2]));
    const V q2 = Simd::Mul(Simd::Set1(16.f / 45), x[1]);
    const V p3 = Simd::Fma(Simd::Set1(1.f / 90), x[0], Simd::Mul(Simd::Set1(2.f / 45), x[2]));
    const V q3 = Simd::Mul(Simd::Set1(1.f / 45), x[1]);
    y[0] = x[0];
    y[1] = Simd::Mul(ninths, Simd::Add(sum, x[1]));
    y[2] = Simd::Mul(ninths, Simd::Sub(sum, x[1]));
    y[3] = Simd::Add(p2, q2);
    y[4] = Simd::Sub(p2, q2);
    y[5] = Simd::Add(p3, q3);
    y[6] = Simd::Sub(p3, q3);
    y[7] = x[2];
  }
  static void OutputColumn(const V x[kIn], V y[kOut]) {
    const V s1 = Simd::Add(x[1], x[2]), d1 = Simd::Sub(x[1], x[2]);  // points +-1
    const V s2 = Simd::Add(x[3], x[4]), d2 = Simd::Sub(x[3], x[4]);  // +-1/2
    const V s3 = Simd::Add(x[5], x[6]), d3 = Simd::Sub(x[5], x[6]);  // +-2
    y[0] = Simd::Add(Simd::Add(x[0], s1), Simd::Add(s2, s3));
    y[1] = Simd::Fma(Simd::Set1(0.5f), d2, Simd::Fma(Simd::Set1(2.f), d3, d1));
    y[2] = Simd::Fma(Simd::Set1(0.25f), s2, Simd::Fma(Simd::Set1(4.f), s3, s1));
    y[3] = Simd::Fma(Simd::Set1(0.125f), d2, Simd::Fma(Simd::Set1(8.f), d3, d1));
    y[4] = Simd::Fma(Simd::Set1(0.0625f), s2, Simd::Fma(Simd::Set1(16.f), s3, s1));
    y[5] = Simd::Add(Simd::Fma(Simd::Set1(0.03125f), d2, Simd::Fma(Simd::Set1(32.f), d3, d1)), x[7]);
  }
};

// A 3x3 convolution at stride 2, 4x4 outputs from a 9x9 input tile, by its four phases: the
// input's even rows and columns meet the kernel's corner taps (a 2-tap kernel each way), the odd
// ones its middle row and column (1 tap). F(4,2) along each 2-tap direction, points 0, +-1, 2,
// infinity: 25 + 20 + 20 + 16 = 81 products per tile instead of 144, on 36 distinct weight
// matrices (the 1-tap directions repeat theirs).
struct S2 {
  static constexpr int kOut = 4, kIn = 9, kStride = 2, kPoints = kStrideTwoPoints;
  // Where each phase's points start: even rows x even columns (5 x 5), even x odd (5 x 4),
  // odd x even (4 x 5), odd x odd (4 x 4).
  static constexpr int kEvenOdd = 25, kOddEven = 45, kOddOdd = 65;
  // The weights of each point, as WinogradConv lays them out: the even-even points' own 25
  // matrices, then one per row of the even-odd phase (25-29), one per column of the odd-even
  // phase (30-34), one for the odd-odd phase (35).
  static int Matrix(int point) {
    if (point < kEvenOdd) return point;
    if (point < kOddEven) return 25 + (point - kEvenOdd) / 4;
    if (point < kOddOdd) return 30 + (point - kOddEven) % 5;
    return 35;
  }
  // B^T x of F(4,2) for the five even samples of one column (or row).
  static void InputColumn(const V x[5], V y[5]) {
    const V two = Simd::Set1(2.f), minus_two = Simd::Set1(-2.f);
    const V d31 = Simd::Sub(x[3], x[1]);
    y[0] = Simd::Fma(two, Simd::Sub(x[0], x[2]), d31);
    y[1] = Simd::Fma(minus_two, x[1], Simd::Sub(x[3], x[2]));
    y[2] = Simd::Fma(two, x[1], Simd::Fma(Simd::Set1(-3.f), x[2], x[3]));
    y[3] = d31;
    y[4] = Simd::Fma(minus_two, d31, Simd::Sub(x[4], x[2]));
  }
  // A^T x of F(4,2).
  static void OutputColumn(const V x[5], V y[4]) {
    const V s12 = Simd::Add(x[1], x[2]), d12 = Simd::Sub(x[1], x[2]);
    y[0] = Simd::Add(Simd::Add(x[0], s12), x[3]);
    y[1] = Simd::Fma(Simd::Set1(2.f), x[3], d12);
    y[2] = Simd::Fma(Simd::Set1(4.f), x[3], s12);
    y[3] = Simd::Add(Simd::Fma(Simd::Set1(8.f), x[3], d12), x[4]);
  }
};

// One kIn x kIn tile (F4, F6; S2 has its own below) at (top, left) of L channels (`plane`
// points at the first, a position's L values at plane + (h * width + w) * block), zero outside
// the image, into dst[point * point_stride]. Column by column, then row by row through a small buffer in L1:
// with the whole tile in variables, the compiler spills most of it (3x slower).
template <class T>
inline void TransformInputTile(const WinogradChunk& c, const float* plane, int64_t top, int64_t left, float* dst,
                               int64_t point_stride) {
  constexpr int n = T::kIn;
  alignas(64) float half[n * n * L];  // B^T d
  const int64_t row_step = c.in_width * c.block;
  if (top >= 0 && left >= 0 && top + n <= c.in_height && left + n <= c.in_width) {  // most tiles
    const float* corner = plane + top * row_step + left * c.block;
    // The columns the next tile of the row adds, fetched ahead: 2-3 % off the AVX2 path's
    // Winograd layers (no change with AVX-512).
    for (int i = 0; i < n; ++i) {
      for (int j = n; j < n + T::kOut; ++j) __builtin_prefetch(corner + i * row_step + j * c.block);
    }
    for (int j = 0; j < n; ++j) {
      V x[n], y[n];
      for (int i = 0; i < n; ++i) x[i] = Simd::Load(corner + i * row_step + j * c.block);
      T::InputColumn(x, y);
      for (int i = 0; i < n; ++i) Simd::Store(half + (i * n + j) * L, y[i]);
    }
  } else {
    for (int j = 0; j < n; ++j) {
      const int64_t w = left + j;
      V x[n], y[n];
      for (int i = 0; i < n; ++i) {
        const int64_t h = top + i;
        x[i] = h >= 0 && h < c.in_height && w >= 0 && w < c.in_width ? Simd::Load(plane + h * row_step + w * c.block)
                                                                : Simd::Zero();
      }
      T::InputColumn(x, y);
      for (int i = 0; i < n; ++i) Simd::Store(half + (i * n + j) * L, y[i]);
    }
  }
  for (int i = 0; i < n; ++i) {
    V x[n], y[n];
    for (int j = 0; j < n; ++j) x[j] = Simd::Load(half + (i * n + j) * L);
    T::InputColumn(x, y);
    for (int j = 0; j < n; ++j) Simd::Store(dst + (i * n + j) * point_stride, y[j]);
  }
}

// S2's 81 points of one 9 x 9 input tile at (top, left): column by column, each column's even
// samples transformed (into `even` for the even columns, straight to their points for the odd
// ones) and its odd samples kept; then the rows of both halves.
template <>
inline void TransformInputTile<S2>(const WinogradChunk& c, const float* plane, int64_t top, int64_t left,
                                   float* dst, int64_t point_stride) {
  constexpr int n = S2::kIn;
  alignas(64) float even[5 * 5 * L];      // B^T of the even rows, at the even columns
  alignas(64) float odd_rows[4 * 5 * L];  // the odd rows at the even columns
  const int64_t row_step = c.in_width * c.block;
  const bool inside = top >= 0 && left >= 0 && top + n <= c.in_height && left + n <= c.in_width;
  if (inside) {  // the columns the next tile of the row adds
    const float* corner = plane + top * row_step + left * c.block;
    for (int i = 0; i < n; ++i) {
      for (int j = n; j < n + 8; j += static_cast<int>(16 / c.block)) {
        __builtin_prefetch(corner + i * row_step + j * c.block);
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    const int64_t w = left + j;
    V x[n];
    for (int i = 0; i < n; ++i) {
      const int64_t h = top + i;
      x[i] = inside || (h >= 0 && h < c.in_height && w >= 0 && w < c.in_width)
                 ? Simd::Load(plane + h * row_step + w * c.block)
                 : Simd::Zero();
    }
    const V e[5] = {x[0], x[2], x[4], x[6], x[8]};
    V y[5];
    S2::InputColumn(e, y);
    if (j % 2 == 0) {
      for (int u = 0; u < 5; ++u) Simd::Store(even + (u * 5 + j / 2) * L, y[u]);
      for (int i = 0; i < 4; ++i) Simd::Store(odd_rows + (i * 5 + j / 2) * L, x[2 * i + 1]);
    } else {
      for (int u = 0; u < 5; ++u) Simd::Store(dst + (S2::kEvenOdd + u * 4 + j / 2) * point_stride, y[u]);
      for (int i = 0; i < 4; ++i) Simd::Store(dst + (S2::kOddOdd + i * 4 + j / 2) * point_stride, x[2 * i + 1]);
    }
  }
  for (int u = 0; u < 5; ++u) {
    V x[5], y[5];
    for (int v = 0; v < 5; ++v) x[v] = Simd::Load(even + (u * 5 + v) * L);
    S2::InputColumn(x, y);
    for (int v = 0; v < 5; ++v) Simd::Store(dst + (u * 5 + v) * point_stride, y[v]);
  }
  for (int i = 0; i < 4; ++i) {
    V x[5], y[5];
    for (int v = 0; v < 5; ++v) x[v] = Simd::Load(odd_rows + (i * 5 + v) * L);
    S2::InputColumn(x, y);
    for (int v = 0; v < 5; ++v) Simd::Store(dst + (S2::kOddEven + i * 5 + v) * point_stride, y[v]);
  }
}

// Row `i` of a tile's L output channels, y[0..m) at (h, left): plus bias and residual, ReLU,
// stored where they lie inside the image; with heads, multiplied instead by the heads' weights
// of these channels (`head_weights`) into the tile's lanes of their sums (`head_sums`; `first`:
// the first channels, which start them).
template <int m>
inline void StoreOutputRow(const WinogradChunk& c, const V y[m], int i, int64_t h, int64_t left,
                           int64_t plane_offset, V bias, const float* head_weights, float* head_sums, bool first) {
  for (int j = 0; j < m; ++j) {
    const int64_t w = left + j;
    if (w >= c.width) break;
    const int64_t at = plane_offset + (h * c.width + w) * c.block;
    V v = Simd::Add(y[j], bias);
    if (c.residual) v = Simd::Add(v, Simd::Load(c.residual + at));
    if (c.relu) v = Simd::Max(v, Simd::Zero());
    if (c.heads == 0) {
      Simd::Store(c.out + at, v);
      continue;
    }
    float* sums = head_sums + (i * m + j) * c.heads * L;
    for (int q = 0; q < c.heads; ++q) {
      const V hw = Simd::Load(head_weights + q * c.out_channels);
      Simd::Store(sums + q * L, first ? Simd::Mul(v, hw) : Simd::Fma(v, hw, Simd::Load(sums + q * L)));
    }
  }
}

// One tile's L output channels (F4, F6; S2 has its own below) from `src`
// (src[point * point_stride]): A^T m A, then StoreOutputRow for each row inside the image.
template <class T>
inline void TransformOutputTile(const WinogradChunk& c, const float* src, int64_t point_stride, int64_t top,
                                int64_t left, int64_t plane_offset, V bias, const float* head_weights,
                                float* head_sums, bool first) {
  constexpr int n = T::kIn, m = T::kOut;
  alignas(64) float half[m * n * L];  // A^T m
  for (int j = 0; j < n; ++j) {
    V x[n], y[m];
    for (int i = 0; i < n; ++i) x[i] = Simd::Load(src + (i * n + j) * point_stride);
    T::OutputColumn(x, y);
    for (int i = 0; i < m; ++i) Simd::Store(half + (i * n + j) * L, y[i]);
  }
  for (int i = 0; i < m; ++i) {
    if (top + i >= c.height) break;
    V x[n], y[m];
    for (int j = 0; j < n; ++j) x[j] = Simd::Load(half + (i * n + j) * L);
    T::OutputColumn(x, y);
    StoreOutputRow<m>(c, y, i, top + i, left, plane_offset, bias, head_weights, head_sums, first);
  }
}

// S2's 4 x 4 outputs from its four phases' products (ee, eo, oe, oo: even or odd rows, then
// columns): A^T ee A + A^T eo + oe A + oo, oe added before the rows' A^T, eo after the columns'.
template <>
inline void TransformOutputTile<S2>(const WinogradChunk& c, const float* src, int64_t point_stride, int64_t top,
                                    int64_t left, int64_t plane_offset, V bias, const float* head_weights,
                                    float* head_sums, bool first) {
  alignas(64) float half[4 * 5 * L];  // A^T ee + oe
  alignas(64) float odd[4 * 4 * L];   // A^T eo + oo
  for (int v = 0; v < 5; ++v) {
    V x[5], y[4];
    for (int u = 0; u < 5; ++u) x[u] = Simd::Load(src + (u * 5 + v) * point_stride);
    S2::OutputColumn(x, y);
    for (int i = 0; i < 4; ++i) {
      const V p = Simd::Load(src + (S2::kOddEven + i * 5 + v) * point_stride);
      Simd::Store(half + (i * 5 + v) * L, Simd::Add(y[i], p));
    }
  }
  for (int j = 0; j < 4; ++j) {
    V x[5], y[4];
    for (int u = 0; u < 5; ++u) x[u] = Simd::Load(src + (S2::kEvenOdd + u * 4 + j) * point_stride);
    S2::OutputColumn(x, y);
    for (int i = 0; i < 4; ++i) {
      const V p = Simd::Load(src + (S2::kOddOdd + i * 4 + j) * point_stride);
      Simd::Store(odd + (i * 4 + j) * L, Simd::Add(y[i], p));
    }
  }
  for (int i = 0; i < 4; ++i) {
    if (top + i >= c.height) break;
    V x[5], y[4];
    for (int v = 0; v < 5; ++v) x[v] = Simd::Load(half + (i * 5 + v) * L);
    S2::OutputColumn(x, y);
    for (int j = 0; j < 4; ++j) y[j] = Simd::Add(y[j], Simd::Load(odd + (i * 4 + j) * L));
    StoreOutputRow<4>(c, y, i, top + i, left, plane_offset, bias, head_weights, head_sums, first);
  }
}

// With heads: each output position's sums of its lanes plus the heads' bias, into out's first
// block.
template <class T>
inline void StoreHeads(const WinogradChunk& c) {
  constexpr int m = T::kOut;
  for (int64_t t = 0; t < c.num_tiles; ++t) {
    const int64_t tile = c.first_tile + t, top = tile / c.tiles_wide * m, left = tile % c.tiles_wide * m;
    for (int i = 0; i < m && top + i < c.height; ++i) {
      for (int j = 0; j < m && left + j < c.width; ++j) {
        const float* sums = c.head_sums + ((t * m + i) * m + j) * c.heads * L;
        float* to = c.out + ((top + i) * c.width + left + j) * c.block;
        for (int q = 0; q < c.block; ++q) {
          float sum = 0.f;
          if (q < c.heads) {
            sum = c.head_bias[q];
            for (int lane = 0; lane < L; ++lane) sum += sums[q * L + lane];
          }
          to[q] = sum;
        }
      }
    }
  }
}

// products[rows x 16 * Panels] (+)= transformed[rows x depth] x panels[depth x 16 * Panels], a
// row of transformed tiles every `tile_step` floats and of products every `row_step`; the panels
// lie `panel_step` floats apart and their products side by side; `accumulate`: added to the
// products there. `rows` <= kRows (the rows past it repeat the last one and are not stored).
// Each product sums 16 channels at a time and adds those partial sums: the rounding error of a
// sum of n terms one by one grows with n, in blocks with 16 + n / 16. Summed one by one, the
// network's neck feature used 105 % of its parity tolerance on an AVX-512 Zen 5 (97 % on an
// AVX2 Zen 3); in blocks of 16, 71 % (oneDNN's Winograd: 77 %).
template <int Panels>
inline void MultiplyBlock(const float* transformed, int64_t depth, int64_t tile_step, int rows, const float* panel,
                          int64_t panel_step, float* products, int64_t row_step, bool accumulate) {
  constexpr int kVectors = 16 / L, kColumns = Panels * kVectors;
  V total[kTotalsInRegisters ? kRows : 1][kColumns];
  const float* row[kRows];
  for (int r = 0; r < kRows; ++r) {
    row[r] = transformed + (r < rows ? r : rows - 1) * tile_step;
    if constexpr (kTotalsInRegisters) {
      for (int v = 0; v < kColumns; ++v) total[r][v] = Simd::Zero();
    }
  }
  for (int64_t k0 = 0; k0 < depth; k0 += 16) {  // depth is a multiple of 16
    V part[kRows][kColumns];
    for (int r = 0; r < kRows; ++r) {
      for (int v = 0; v < kColumns; ++v) part[r][v] = Simd::Zero();
    }
    for (int64_t k = k0; k < k0 + 16; ++k) {
      V b[kColumns];
      for (int q = 0; q < Panels; ++q) {
        for (int v = 0; v < kVectors; ++v) b[q * kVectors + v] = Simd::Load(panel + q * panel_step + k * 16 + v * L);
      }
      for (int r = 0; r < kRows; ++r) {
        const V a = Simd::Set1(row[r][k]);
        for (int v = 0; v < kColumns; ++v) part[r][v] = Simd::Fma(a, b[v], part[r][v]);
      }
    }
    if constexpr (kTotalsInRegisters) {
      for (int r = 0; r < kRows; ++r) {
        for (int v = 0; v < kColumns; ++v) total[r][v] = Simd::Add(total[r][v], part[r][v]);
      }
    } else {
      for (int r = 0; r < rows; ++r) {
        for (int v = 0; v < kColumns; ++v) {
          float* at = products + r * row_step + v * L;
          Simd::Store(at, k0 == 0 && !accumulate ? part[r][v] : Simd::Add(Simd::Load(at), part[r][v]));
        }
      }
    }
  }
  if constexpr (kTotalsInRegisters) {
    for (int r = 0; r < rows; ++r) {
      for (int v = 0; v < kColumns; ++v) {
        float* at = products + r * row_step + v * L;
        Simd::Store(at, accumulate ? Simd::Add(Simd::Load(at), total[r][v]) : total[r][v]);
      }
    }
  }
}

// With the kernels kept: every point's weights of `num_panels` panels of 16 output channels from
// `first_panel` and the input channels [k0, k0 + depth), G g G^T of their 3x3 kernels, into
// c.weight_block[point][panel][channel][16].
template <class T>
inline void TransformKernelBlock(const WinogradChunk& c, int64_t first_panel, int num_panels, int64_t k0,
                                 int64_t depth) {
  constexpr int n = T::kIn;
  const int64_t point_step = WeightBlockPointStep(num_panels, depth);
  for (int q = 0; q < num_panels; ++q) {
    for (int64_t k = 0; k < depth; ++k) {
      const float* g = c.weights + ((first_panel + q) * c.in_channels + k0 + k) * 9 * 16;
      float* to = c.weight_block + (q * depth + k) * 16;
      for (int v = 0; v < 16 / L; ++v) {
        V gg[n][3];  // G g, column by column of the kernel
        for (int b = 0; b < 3; ++b) {
          const V x[3] = {Simd::Load(g + b * 16 + v * L), Simd::Load(g + (3 + b) * 16 + v * L),
                          Simd::Load(g + (6 + b) * 16 + v * L)};
          V y[n];
          T::WeightColumn(x, y);
          for (int i = 0; i < n; ++i) gg[i][b] = y[i];
        }
        for (int i = 0; i < n; ++i) {  // then (G g) G^T, row by row
          V y[n];
          T::WeightColumn(gg[i], y);
          for (int j = 0; j < n; ++j) Simd::Store(to + (i * n + j) * point_step + v * L, y[j]);
        }
      }
    }
  }
}

// One point's product over every tile of the chunk, kRows tiles at a time: `a` the point's
// transformed tiles (a tile every in_channels floats) from their first channel of the sum, `b`
// its weights of `num_panels` (kPanels or 1) panels `panel_step` floats apart, `prod` where the
// products of the first tile go.
inline void MultiplyTiles(const WinogradChunk& c, const float* a, int64_t depth, int num_panels, const float* b,
                          int64_t panel_step, float* prod, bool accumulate) {
  const int64_t nt = c.num_tiles, step = c.pass_channels;
  for (int64_t t = 0; t < nt; t += kRows) {
    const int rows = static_cast<int>(nt - t < kRows ? nt - t : kRows);
    const float* tiles = a + t * c.in_channels;
    if (num_panels == kPanels) {
      MultiplyBlock<kPanels>(tiles, depth, c.in_channels, rows, b, panel_step, prod + t * step, step, accumulate);
    } else {
      MultiplyBlock<1>(tiles, depth, c.in_channels, rows, b, panel_step, prod + t * step, step, accumulate);
    }
  }
}

// Step 2 of a pass (output channels [first, first + width)) with the weights stored transformed:
// one product per point, products[point] = transformed[point] x weights[point][pass].
template <class T>
inline void MultiplyPoints(const WinogradChunk& c, int64_t first, int64_t width) {
  const int64_t panels = c.out_channels / 16, panel_step = c.in_channels * 16, last = (first + width) / 16;
  for (int p = 0; p < T::kPoints; ++p) {
    const float* a = c.transformed + p * c.transformed_stride;
    float* prod = c.products + p * c.products_stride;
    for (int64_t panel = first / 16; panel < last; panel += kPanels) {
      const float* b = c.weights + (T::Matrix(p) * panels + panel) * panel_step;
      const int num_panels = last - panel >= kPanels ? kPanels : 1;
      MultiplyTiles(c, a, c.in_channels, num_panels, b, panel_step, prod + (panel * 16 - first), false);
    }
  }
}

// The same with the kernels kept: block by block of panels and input channels, each block's
// weights transformed (TransformKernelBlock) then used by every point's product while they are
// in the cache, the products summed over the blocks of input channels.
template <class T>
inline void MultiplyPointsFromKernels(const WinogradChunk& c, int64_t first, int64_t width) {
  static_assert(kPanels <= kWeightBlockPanels && kKernelBlockChannels <= kWeightBlockChannels,
                "a weight block holds the products' register block and its channels");
  const int64_t last = (first + width) / 16;
  for (int64_t panel = first / 16; panel < last; panel += kPanels) {
    const int num_panels = last - panel >= kPanels ? kPanels : 1;
    for (int64_t k0 = 0; k0 < c.in_channels; k0 += kKernelBlockChannels) {
      const int64_t depth = c.in_channels - k0 < kKernelBlockChannels ? c.in_channels - k0 : kKernelBlockChannels;
      TransformKernelBlock<T>(c, panel, num_panels, k0, depth);
      const int64_t point_step = WeightBlockPointStep(num_panels, depth);
      for (int p = 0; p < T::kPoints; ++p) {
        MultiplyTiles(c, c.transformed + p * c.transformed_stride + k0, depth, num_panels,
                      c.weight_block + p * point_step, depth * 16,
                      c.products + p * c.products_stride + (panel * 16 - first), k0 > 0);
      }
    }
  }
}

template <class T>
inline void RunChunkOf(const WinogradChunk& c) {
  constexpr int m = T::kOut;
  const int64_t nt = c.num_tiles, plane = c.height * c.width * c.block, in_plane = c.in_height * c.in_width * c.block;
  // 1. Every input channel's tiles, the inputs side by side: transformed[point][tile][channel].
  // Tile by tile, its channel groups one after the other, so that each point's stores fill
  // whole cache lines at once (AVX2's groups of 8 are half a line; channel group by channel
  // group, the 16-channel level 0 took 8.1-9.4 against 6.7-8.0 ms on that path).
  for (int64_t t = 0; t < nt; ++t) {
    const int64_t tile = c.first_tile + t, top = tile / c.tiles_wide * m * T::kStride - 1,
                  left = tile % c.tiles_wide * m * T::kStride - 1;
    int64_t first_channel = 0;
    for (int i = 0; i < c.num_inputs; ++i) {
      for (int64_t ch = 0; ch < c.input_channels[i]; ch += L) {
        const float* at = c.inputs[i] + ch / c.block * in_plane + ch % c.block;
        float* to = c.transformed + t * c.in_channels + first_channel + ch;
        TransformInputTile<T>(c, at, top, left, to, c.transformed_stride);
      }
      first_channel += c.input_channels[i];
    }
  }
  // Then pass by pass over the chunk's output channels, a few panels of 16 at a time:
  // 2. one product per point: products[point] = transformed[point] x weights[point][pass];
  // 3. back to output tiles, channel group by channel group (the tiles of a chunk lie side by
  //    side in a row: each group's stores then stay within a few pages).
  // Only a pass's products are held, so that more tiles fit a chunk (each weight read from
  // memory then serves more of them).
  const int64_t step = c.pass_channels;
  for (int64_t first = c.first_out; first < c.first_out + c.num_out; first += step) {
    const int64_t width = c.first_out + c.num_out - first < step ? c.first_out + c.num_out - first : step;
    if constexpr (T::kStride == 1) {  // WinogradConv keeps no kernels at stride 2
      if (c.kernels_kept) {
        MultiplyPointsFromKernels<T>(c, first, width);
      } else {
        MultiplyPoints<T>(c, first, width);
      }
    } else {
      MultiplyPoints<T>(c, first, width);
    }
    const auto output_tile = [&](int64_t t, int64_t k) {
      const int64_t tile = c.first_tile + t, top = tile / c.tiles_wide * m, left = tile % c.tiles_wide * m;
      const float* src = c.products + t * step + (k - first);
      const int64_t plane_offset = k / c.block * plane + k % c.block;
      const float* head_weights = c.heads > 0 ? c.head_weights + k : nullptr;
      float* head_sums = c.heads > 0 ? c.head_sums + t * m * m * c.heads * L : nullptr;
      TransformOutputTile<T>(c, src, c.products_stride, top, left, plane_offset, Simd::Load(c.bias + k),
                             head_weights, head_sums, k == 0);
    };
    if (c.heads == 0) {
      for (int64_t k = first; k < first + width; k += L) {
        for (int64_t t = 0; t < nt; ++t) output_tile(t, k);
      }
    } else {  // tile by tile: its sums stay in L1 through the pass
      for (int64_t t = 0; t < nt; ++t) {
        for (int64_t k = first; k < first + width; k += L) output_tile(t, k);
      }
    }
  }
  if (c.heads > 0) StoreHeads<T>(c);
}

inline void RunChunk(const WinogradChunk& c) {
  if (c.stride == 2) {
    RunChunkOf<S2>(c);
  } else if (c.output_tile == 6) {
    RunChunkOf<F6>(c);
  } else {
    RunChunkOf<F4>(c);
  }
}
