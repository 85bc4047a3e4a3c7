#pragma once

// Comparing all pairs in order: the independent route the closest pair is checked against, in
// closest_pair_test.cc and tests/fuzz/fuzz_closest_pair.cc. The squares are computed as the
// finder computes them (no std::hypot), so that equal means equal to the last bit; a tie keeps
// the first pair, the smallest (first, second).

#include <cmath>
#include <vector>

#include "engine/closest_pair.h"

namespace guk::testing {

// q stacked (x, y, θ) per robot.
inline ClosestPair AllPairsClosest(const std::vector<double>& q) {
  ClosestPair best;
  double best_sq = best.distance;
  const int n = static_cast<int>(q.size() / 3);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const double dx = q[3 * j] - q[3 * i], dy = q[3 * j + 1] - q[3 * i + 1];
      const double d_sq = dx * dx + dy * dy;
      if (d_sq < best_sq) {
        best_sq = d_sq;
        best.first = i;
        best.second = j;
      }
    }
  }
  if (best.first >= 0) best.distance = std::sqrt(best_sq);
  return best;
}

}  // namespace guk::testing
