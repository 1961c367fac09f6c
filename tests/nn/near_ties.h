// Discrete outputs (an argmax, the top-K peaks after NMS) of a float computation against a
// reference recorded on another CPU. Another summation order moves every float by up to the
// numeric tolerance `tol` of the comparison of the values themselves; a discrete result can then
// differ only where the reference's own margin is within 2 * tol (both sides may move by tol).
// Such near-ties are skipped and counted, everything else must be equal, and Check() fails when
// more than a stated fraction was skipped, so that a test cannot quietly become empty.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace monolss::testing {

// A discrete comparison may skip at most this fraction of its items as near-ties. Measured on
// the fixture: 3 of the 50 attention rows of the real case (each within 1e-6 of a tie: the
// near-untrained weights give nearly equal cells), none of the synthetic case's, no peaks.
constexpr double kMaxNearTieFraction = 0.2;

// The absolute tolerance of the LSS attention logits (the RoI heads from the official RoI
// features; values up to 0.83), which sets the argmax's near-tie margin. Measured against the
// AVX-512 fixture on an AVX2-only CPU, oneDNN at AVX2, AVX and SSE4.1 and ATen at avx2 and
// default, for the engine and the LibTorch network: at most 7.1e-7, a 14x margin.
constexpr double kAttentionTol = 1e-5;

// One "[  PARITY  ]" line: a comparison's largest difference, printed whether it passes or not,
// so that the logs of the runs on each instruction set are the measured spreads.
void PrintParity(const std::string& what, double max_diff, double max_want, double atol,
                 double rtol);

struct DiscreteComparison {
  std::string what;
  int compared = 0;   // decided by a margin above 2 * tol: equal, or a mismatch below
  int near_ties = 0;  // skipped
  std::vector<std::string> mismatches;

  // Fails on any mismatch, or when more than `max_tie_fraction` of all items were near-ties.
  // Prints the count of near-ties either way.
  ::testing::AssertionResult Check(double max_tie_fraction) const;
};

// Row-wise argmax (the first maximum, as torch's and ours) of `rows` rows of `row_length`
// reference logits against `got`. Row r is a near-tie when its top-1 minus top-2 is <= 2 * tol.
// `near_tie_rows`, when given, receives the rows that were skipped.
DiscreteComparison CompareArgmax(const std::string& what, const std::vector<int64_t>& got,
                                 const std::vector<float>& reference_logits, int row_length,
                                 double tol, std::vector<bool>* near_tie_rows = nullptr);

// A peak of the top-K after the heatmap's 3x3 max-pool NMS.
struct RankedPeak {
  int64_t cell;  // y * width + x
  int cls;
  float score;
};

// Our top-K against the reference's, given the reference's full score maps (classes x height x
// width, after sigmoid and clamp) and the tolerance of a score. A reference peak missing from
// ours, or one of ours missing from the reference, is a near-tie when it is within 2 * tol of
// the K-th score (the list's boundary) or of a 3x3 neighbour (NMS may keep the other); a pair in
// the other order is a near-tie when their reference scores are within 2 * tol. Peaks present in
// both must also have scores within tol.
DiscreteComparison ComparePeaks(const std::string& what, const std::vector<RankedPeak>& got,
                                const std::vector<RankedPeak>& want,
                                const std::vector<float>& reference_scores, int64_t height,
                                int64_t width, double tol);

}  // namespace monolss::testing
