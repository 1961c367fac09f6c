// Internal to the preprocessing (preprocess.h): PIL's bilinear resampling of one output row
// (through an affine or a sample map), four pixels at a time with AVX2 (pil_rows_avx2.cc,
// compiled for AVX2 without FMA; it runs only where the CPU reports AVX2). Bit for bit the
// scalar sampling of preprocess.cc: the same double operations in the same order, each rounded
// on its own. Plain data only: this header is shared by translation units compiled for
// different instruction sets.
#pragma once

#include <cstdint>

namespace monolss::detect {

struct PilSource {
  const uint8_t* data;  // rows x cols pixels of 3 bytes, a row every `step` bytes
  int64_t step;
  int cols, rows;       // cols >= 2; rows * step < 2^31 (byte offsets in 32 bits)
};

// Output pixels [0, count) of output row `y` (count a multiple of 4) into `out` (3 bytes per
// pixel), through the output-to-source affine `a` (2x3, row-major, PIL's data).
void PilAffineRowAvx2(const PilSource& source, const double* a, int y, int count, uint8_t* out);

// The same at the source positions `at` (count pairs of floats: x, y in pixel-edge coordinates,
// a row of a CV_32FC2 sample map).
void PilMapRowAvx2(const PilSource& source, const float* at, int count, uint8_t* out);

}  // namespace monolss::detect
