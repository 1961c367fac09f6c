#include "tests/nn/near_ties.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace monolss::testing {

void PrintParity(const std::string& what, double max_diff, double max_want, double atol,
                 double rtol) {
  std::printf("[  PARITY  ] %s: max abs diff %.3g (max |want| %.3g; atol %.3g, rtol %.3g)\n",
              what.c_str(), max_diff, max_want, atol, rtol);
}

::testing::AssertionResult DiscreteComparison::Check(double max_tie_fraction) const {
  const int total = compared + near_ties;
  std::printf("[ NEAR-TIE ] %s: %d compared, %d near-ties skipped\n", what.c_str(), compared,
              near_ties);
  if (!mismatches.empty()) {
    auto failure = ::testing::AssertionFailure();
    failure << what << ": " << mismatches.size() << " of " << compared << " compared items differ:";
    for (size_t i = 0; i < std::min<size_t>(mismatches.size(), 8); ++i)
      failure << "\n  " << mismatches[i];
    return failure;
  }
  if (total == 0 || near_ties > max_tie_fraction * total) {
    return ::testing::AssertionFailure()
           << what << ": " << near_ties << " of " << total
           << " items are near-ties, more than the allowed " << max_tie_fraction * 100
           << " %: the comparison would say little";
  }
  return ::testing::AssertionSuccess();
}

DiscreteComparison CompareArgmax(const std::string& what, const std::vector<int64_t>& got,
                                 const std::vector<float>& reference_logits, int row_length,
                                 double tol, std::vector<bool>* near_tie_rows) {
  DiscreteComparison c;
  c.what = what;
  const size_t rows = reference_logits.size() / row_length;
  if (near_tie_rows) near_tie_rows->assign(rows, false);
  if (got.size() != rows) {
    c.mismatches.push_back("sizes differ: " + std::to_string(got.size()) + " vs " +
                           std::to_string(rows));
    return c;
  }
  for (size_t r = 0; r < rows; ++r) {
    const float* row = reference_logits.data() + r * row_length;
    int best = 0;
    for (int i = 1; i < row_length; ++i) {
      if (row[i] > row[best]) best = i;
    }
    float second = -INFINITY;
    for (int i = 0; i < row_length; ++i) {
      if (i != best) second = std::max(second, row[i]);
    }
    if (!(row[best] - second > 2 * tol)) {
      ++c.near_ties;
      if (near_tie_rows) (*near_tie_rows)[r] = true;
      continue;
    }
    ++c.compared;
    if (got[r] != best) {
      c.mismatches.push_back("row " + std::to_string(r) + ": " + std::to_string(got[r]) +
                             " instead of " + std::to_string(best) + " (margin " +
                             std::to_string(row[best] - second) + ")");
    }
  }
  return c;
}

namespace {

// Whether a 3x3 neighbour's reference score is within `gap` of the cell's: NMS may then keep
// either of them.
bool NearNmsTie(const std::vector<float>& scores, int64_t height, int64_t width, int cls,
                int64_t cell, double gap) {
  const float* map = scores.data() + cls * height * width;
  const int64_t y = cell / width, x = cell % width;
  for (int64_t dy = -1; dy <= 1; ++dy) {
    for (int64_t dx = -1; dx <= 1; ++dx) {
      const int64_t ny = y + dy, nx = x + dx;
      if ((dy || dx) && ny >= 0 && ny < height && nx >= 0 && nx < width &&
          std::abs(map[ny * width + nx] - map[cell]) <= gap) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace

DiscreteComparison ComparePeaks(const std::string& what, const std::vector<RankedPeak>& got,
                                const std::vector<RankedPeak>& want,
                                const std::vector<float>& reference_scores, int64_t height,
                                int64_t width, double tol) {
  DiscreteComparison c;
  c.what = what;
  if (got.size() != want.size() || want.empty()) {
    c.mismatches.push_back("sizes differ: " + std::to_string(got.size()) + " vs " +
                           std::to_string(want.size()));
    return c;
  }
  const double gap = 2 * tol;
  const float boundary = want.back().score;
  const auto reference_score = [&](const RankedPeak& p) {
    return reference_scores[p.cls * height * width + p.cell];
  };
  std::map<std::pair<int, int64_t>, size_t> want_rank, got_rank;
  for (size_t i = 0; i < want.size(); ++i) want_rank[{want[i].cls, want[i].cell}] = i;
  for (size_t i = 0; i < got.size(); ++i) got_rank[{got[i].cls, got[i].cell}] = i;
  const auto name = [](const RankedPeak& p) {
    return "class " + std::to_string(p.cls) + " cell " + std::to_string(p.cell);
  };
  // Membership: each peak of either list must be in the other unless it is a near-tie.
  std::vector<std::pair<size_t, size_t>> matched;  // (rank in got, rank in want)
  for (size_t i = 0; i < want.size(); ++i) {
    const auto it = got_rank.find({want[i].cls, want[i].cell});
    if (it != got_rank.end()) {
      matched.emplace_back(it->second, i);
      continue;
    }
    if (std::abs(want[i].score - boundary) <= gap ||
        NearNmsTie(reference_scores, height, width, want[i].cls, want[i].cell, gap)) {
      ++c.near_ties;
    } else {
      c.mismatches.push_back("reference peak " + std::to_string(i) + " (" + name(want[i]) +
                             ", score " + std::to_string(want[i].score) + ") is missing");
    }
  }
  for (const RankedPeak& p : got) {
    if (want_rank.count({p.cls, p.cell})) continue;
    const float s = reference_score(p);
    if (std::abs(s - boundary) <= gap ||
        NearNmsTie(reference_scores, height, width, p.cls, p.cell, gap)) {
      ++c.near_ties;
    } else {
      c.mismatches.push_back("an extra peak (" + name(p) + ", reference score " +
                             std::to_string(s) + ")");
    }
  }
  // Order and scores of the peaks in both lists.
  std::vector<bool> out_of_order(want.size(), false);
  for (size_t a = 0; a < matched.size(); ++a) {
    for (size_t b = a + 1; b < matched.size(); ++b) {
      const bool swapped =
          (matched[a].first < matched[b].first) != (matched[a].second < matched[b].second);
      if (!swapped) continue;
      const RankedPeak &pa = want[matched[a].second], &pb = want[matched[b].second];
      if (std::abs(pa.score - pb.score) <= gap) {
        out_of_order[matched[a].second] = out_of_order[matched[b].second] = true;
      } else {
        c.mismatches.push_back(name(pa) + " and " + name(pb) +
                               " are in the other order (reference scores " +
                               std::to_string(pa.score) + ", " + std::to_string(pb.score) + ")");
      }
    }
  }
  for (const auto& [g, w] : matched) {
    if (out_of_order[w]) {
      ++c.near_ties;
      continue;
    }
    ++c.compared;
    if (!(std::abs(got[g].score - want[w].score) <= tol)) {
      c.mismatches.push_back(name(want[w]) + ": score " + std::to_string(got[g].score) +
                             " instead of " + std::to_string(want[w].score));
    }
  }
  return c;
}

}  // namespace monolss::testing
