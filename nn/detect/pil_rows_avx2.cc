// PIL's bilinear resampling of a row with AVX2 (pil_rows.h), through an affine or a sample map:
// four output pixels per step, each operation of the scalar sampling (preprocess.cc) on four
// lanes of doubles. This
// file is compiled with -mavx2 and without FMA, so that no multiply and add are fused into one
// rounding.
#include <immintrin.h>

#ifdef __FMA__
#error "pil_rows_avx2.cc must be compiled without FMA: each multiply and add rounds on its own in PIL"
#endif

#include "monolss/nn/detect/internal/pil_rows.h"

namespace monolss::detect {
namespace {

// The 4 bytes at each lane's byte offset: a pixel's 3 and the next one. In the last column
// they are read from one byte earlier and shifted down, so as not to read past the row (past
// the buffer, at the image's end).
inline __m128i PixelsAt(const uint8_t* data, __m128i offset, __m128i last_column) {
  const __m128i from = _mm_add_epi32(offset, last_column);  // last_column: -1 (all bits) there
  const __m128i gathered = _mm_i32gather_epi32(reinterpret_cast<const int*>(data), from, 1);
  return _mm_srlv_epi32(gathered, _mm_and_si128(last_column, _mm_set1_epi32(8)));
}

inline __m256d Channel(__m128i pixels, int channel) {
  return _mm256_cvtepi32_pd(_mm_and_si128(_mm_srl_epi32(pixels, _mm_cvtsi32_si128(8 * channel)), _mm_set1_epi32(0xff)));
}

inline __m128i Clip(__m128i v, __m128i last) { return _mm_min_epi32(_mm_max_epi32(v, _mm_setzero_si128()), last); }

// Four output pixels sampling the source at (xin, yin), pixel-edge coordinates, into `to`.
inline void SampleFour(const PilSource& s, __m256d xin, __m256d yin, uint8_t* to) {
  const __m256d zero = _mm256_setzero_pd(), half = _mm256_set1_pd(0.5);
  const __m256d xsize = _mm256_set1_pd(s.cols), ysize = _mm256_set1_pd(s.rows);
  const __m128i last_x = _mm_set1_epi32(s.cols - 1), last_y = _mm_set1_epi32(s.rows - 1), one = _mm_set1_epi32(1);
  const __m128i step = _mm_set1_epi32(static_cast<int>(s.step));
  // Each pixel's three bytes of the four lanes' 32-bit words, side by side.
  const __m128i pack = _mm_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  const __m256d inside =
      _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(xin, zero, _CMP_GE_OQ), _mm256_cmp_pd(xin, xsize, _CMP_LT_OQ)),
                    _mm256_and_pd(_mm256_cmp_pd(yin, zero, _CMP_GE_OQ), _mm256_cmp_pd(yin, ysize, _CMP_LT_OQ)));
  if (_mm256_movemask_pd(inside) == 0) {  // all 0
    for (int i = 0; i < 12; ++i) to[i] = 0;
    return;
  }
  xin = _mm256_sub_pd(xin, half);
  yin = _mm256_sub_pd(yin, half);
  const __m256d floor_x = _mm256_floor_pd(xin), floor_y = _mm256_floor_pd(yin);
  const __m256d dx = _mm256_sub_pd(xin, floor_x), dy = _mm256_sub_pd(yin, floor_y);
  // Outside the source (or NaN) the conversions give INT_MIN, which the clipping makes 0.
  const __m128i xi = _mm256_cvttpd_epi32(floor_x), yi = _mm256_cvttpd_epi32(floor_y);
  const __m128i x0 = Clip(xi, last_x), x1 = Clip(_mm_add_epi32(xi, one), last_x);
  const __m128i next_y = _mm_add_epi32(yi, one);
  const __m128i has_row1 =
      _mm_and_si128(_mm_cmpgt_epi32(next_y, _mm_set1_epi32(-1)), _mm_cmpgt_epi32(_mm_set1_epi32(s.rows), next_y));
  const __m256d blend_row1 = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(has_row1));
  const __m128i row0 = _mm_mullo_epi32(Clip(yi, last_y), step), row1 = _mm_mullo_epi32(Clip(next_y, last_y), step);
  const __m128i col0 = _mm_add_epi32(x0, _mm_add_epi32(x0, x0)), col1 = _mm_add_epi32(x1, _mm_add_epi32(x1, x1));
  const __m128i last0 = _mm_cmpeq_epi32(x0, last_x), last1 = _mm_cmpeq_epi32(x1, last_x);
  const __m128i p00 = PixelsAt(s.data, _mm_add_epi32(row0, col0), last0);
  const __m128i p01 = PixelsAt(s.data, _mm_add_epi32(row0, col1), last1);
  const __m128i p10 = PixelsAt(s.data, _mm_add_epi32(row1, col0), last0);
  const __m128i p11 = PixelsAt(s.data, _mm_add_epi32(row1, col1), last1);
  __m128i packed = _mm_setzero_si128();
  for (int b = 0; b < 3; ++b) {
    const __m256d q00 = Channel(p00, b), q01 = Channel(p01, b), q10 = Channel(p10, b), q11 = Channel(p11, b);
    const __m256d v1 = _mm256_add_pd(q00, _mm256_mul_pd(_mm256_sub_pd(q01, q00), dx));
    const __m256d v2 = _mm256_add_pd(q10, _mm256_mul_pd(_mm256_sub_pd(q11, q10), dx));
    const __m256d both = _mm256_add_pd(v1, _mm256_mul_pd(_mm256_sub_pd(v2, v1), dy));
    const __m256d v = _mm256_and_pd(_mm256_blendv_pd(v1, both, blend_row1), inside);
    packed = _mm_or_si128(packed, _mm_sll_epi32(_mm256_cvttpd_epi32(v), _mm_cvtsi32_si128(8 * b)));
  }
  const __m128i bytes = _mm_shuffle_epi8(packed, pack);
  _mm_storel_epi64(reinterpret_cast<__m128i*>(to), bytes);
  const int rest = _mm_extract_epi32(bytes, 2);
  __builtin_memcpy(to + 8, &rest, 4);
}

}  // namespace

void PilAffineRowAvx2(const PilSource& s, const double* a, int y, int count, uint8_t* out) {
  const double yo = y + 0.5;
  // a[0] * xo + a[1] * yo + a[2], as the scalar code sums it.
  const __m256d a0 = _mm256_set1_pd(a[0]), a1yo = _mm256_set1_pd(a[1] * yo), a2 = _mm256_set1_pd(a[2]);
  const __m256d a3 = _mm256_set1_pd(a[3]), a4yo = _mm256_set1_pd(a[4] * yo), a5 = _mm256_set1_pd(a[5]);
  for (int x = 0; x < count; x += 4) {
    const __m256d xo = _mm256_add_pd(_mm256_set1_pd(x), _mm256_setr_pd(0.5, 1.5, 2.5, 3.5));
    const __m256d xin = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a0, xo), a1yo), a2);
    const __m256d yin = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a3, xo), a4yo), a5);
    SampleFour(s, xin, yin, out + 3 * x);
  }
}

void PilMapRowAvx2(const PilSource& s, const float* at, int count, uint8_t* out) {
  for (int x = 0; x < count; x += 4) {
    // (x, y) pairs of four pixels, to doubles (exact): x0 y0 x1 y1 | x2 y2 x3 y3.
    const __m256d first = _mm256_cvtps_pd(_mm_loadu_ps(at + 2 * x));
    const __m256d second = _mm256_cvtps_pd(_mm_loadu_ps(at + 2 * x + 4));
    // unpacklo: x0 x2 x1 x3; the permutation puts them in order (unpackhi: the y).
    const __m256d xs = _mm256_permute4x64_pd(_mm256_unpacklo_pd(first, second), 0xD8);
    const __m256d ys = _mm256_permute4x64_pd(_mm256_unpackhi_pd(first, second), 0xD8);
    SampleFour(s, xs, ys, out + 3 * x);
  }
}

}  // namespace monolss::detect
