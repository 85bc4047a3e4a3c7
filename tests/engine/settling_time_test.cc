// The settling time folded frame by frame against its definition over all frames at once: the
// time of the frame after the last one whose ‖e‖ is at least 1e-3 of the peak.

#include "engine/settling_time.h"

#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace guk {
namespace {

struct Series {
  std::vector<double> t, e;
};

// The definition, with every frame at hand.
std::optional<double> SettlingOfAll(const Series& s) {
  if (s.t.empty()) return std::nullopt;
  double peak = 0;
  for (double e : s.e) peak = std::max(peak, e);
  if (peak == 0) return s.t.front();
  for (std::size_t k = s.t.size(); k-- > 0;) {
    if (s.e[k] >= SettlingTime::kFraction * peak) {
      if (k + 1 == s.t.size()) return std::nullopt;
      return s.t[k + 1];
    }
  }
  return std::nullopt;  // not reached: the peak's frame qualifies
}

SettlingTime Folded(const Series& s) {
  SettlingTime settling;
  for (std::size_t k = 0; k < s.t.size(); ++k) settling.Add(s.t[k], s.e[k]);
  return settling;
}

Series Frames(const std::vector<double>& e) {
  Series s{{}, e};
  for (std::size_t k = 0; k < e.size(); ++k) s.t.push_back(0.1 * static_cast<double>(k));
  return s;
}

TEST(SettlingTimeTest, AgreesWithTheDefinitionOnEdgeCases) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::vector<double>> cases = {
      {},
      {0},
      {0, 0, 0},
      {5},                              // the last frame is the peak: never settled
      {5, 1},                           // 1 ≥ 5e-3: never settled
      {5, 1e-3, 1e-4},                  // settled at the last frame
      {5, 5e-3, 4.9e-3},                // exactly at the threshold counts as above it
      {1e-4, 5, 1e-4, 1e-4},            // a late peak
      {1, 1e-4, 1e-4, 2, 1e-4},         // the peak moves up after a settling
      {1, 1e-4, 0.5, 1e-4, 1e-4},       // a bump above the threshold after a dip
      {3, 3, 3, 1e-9},                  // ties at the peak
      {0, 0, 2, 0, 0},                  // zeros around one frame
      {1, nan, 1e-4, 1e-4},             // NaN frames count as below
      {nan, nan},                       // NaN only: no peak, as all zero
      {2, 1e-3 * 2, 1e-3 * 2, 1e-5},    // ties at the threshold
      {1, 1e-4, 1e-3, 1e-3, 1e-4, 0.9}  // a tie that a later, larger frame replaces
  };
  for (const std::vector<double>& e : cases) {
    const Series s = Frames(e);
    EXPECT_EQ(Folded(s).Value(), SettlingOfAll(s)) << ::testing::PrintToString(e);
  }
}

TEST(SettlingTimeTest, AgreesWithTheDefinitionOnRandomRuns) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int run = 0; run < 2000; ++run) {
    const int frames = 1 + static_cast<int>(unit(rng) * 300);
    std::vector<double> e;
    double level = 10 * unit(rng);
    for (int k = 0; k < frames; ++k) {
      // A decay with bumps, plateaus of repeated values and exact zeros.
      const double draw = unit(rng);
      if (draw < 0.1) {
        level *= 20 * unit(rng);
      } else if (draw < 0.8) {
        level *= 0.7 + 0.25 * unit(rng);
      }
      e.push_back(draw > 0.97 ? 0.0 : level);
    }
    const Series s = Frames(e);
    ASSERT_EQ(Folded(s).Value(), SettlingOfAll(s)) << "run " << run;
  }
}

TEST(SettlingTimeTest, KeepsOnlyTheFramesOfTheDecayNotTheWholeRun) {
  // ‖e‖ = e^{-t/10} over 10⁵ frames of 0.1 s: from the peak to 1e-3 of it takes 10 ln 1000 ≈
  // 69.1 s, 691 frames; after that no frame is kept.
  SettlingTime settling;
  std::vector<double> e;
  for (int k = 0; k < 100000; ++k) e.push_back(std::exp(-0.01 * k));
  const Series s = Frames(e);
  for (std::size_t k = 0; k < s.t.size(); ++k) settling.Add(s.t[k], s.e[k]);
  EXPECT_EQ(settling.Value(), SettlingOfAll(s));
  EXPECT_LE(settling.kept(), 691u);
  // An oscillation that never settles keeps one frame per new level, not every frame.
  SettlingTime oscillating;
  for (int k = 0; k < 100000; ++k) oscillating.Add(0.1 * k, 1 + std::sin(0.3 * k));
  EXPECT_EQ(oscillating.Value(), std::nullopt);
  EXPECT_LE(oscillating.kept(), 30u);
}

}  // namespace
}  // namespace guk
