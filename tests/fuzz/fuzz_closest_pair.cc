// libFuzzer: the closest pair of min_robot_distance. The input is robots' (x, y), 16 bytes each
// (any doubles: NaN, infinities, subnormals, 1e308), at most 512 robots; the finder's answer
// must be that of comparing all pairs in order (at distance 0, a pair at 0), in all three of its
// branches (all pairs, the grid, divide and conquer). No input may crash, hang or hit undefined
// behaviour.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "engine/closest_pair.h"
#include "tests/engine/closest_pair_all_pairs.h"

namespace {

constexpr std::size_t kMaxRobots = 512;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::size_t robots = std::min(size / 16, kMaxRobots);
  std::vector<double> q(3 * robots, 0.0);
  bool finite = true;
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (std::size_t i = 0; i < robots; ++i) {
    for (int k = 0; k < 2; ++k) {
      std::memcpy(&q[3 * i + k], data + 16 * i + 8 * k, 8);
      finite = finite && std::isfinite(q[3 * i + k]);
      lo[k] = std::min(lo[k], q[3 * i + k]);
      hi[k] = std::max(hi[k], q[3 * i + k]);
    }
  }
  static guk::ClosestPairFinder finder;  // kept between inputs, as a simulation keeps it
  const guk::ClosestPair got = finder.Find(q.data(), static_cast<int>(robots));
  // The contract of closest_pair.h: no pair when a coordinate or a side of the box is not
  // finite (the run fails at such a state), else the pair all pairs name.
  const bool answerable = finite && std::isfinite(hi[0] - lo[0]) && std::isfinite(hi[1] - lo[1]);
  const guk::ClosestPair want = answerable ? guk::testing::AllPairsClosest(q) : guk::ClosestPair{};
  if (got.distance != want.distance) __builtin_trap();
  if (want.distance > 0 && (got.first != want.first || got.second != want.second)) {
    __builtin_trap();
  }
  if (want.distance == 0) {  // a pair at 0, not necessarily the smallest (closest_pair.h)
    if (got.first < 0 || got.first >= got.second) __builtin_trap();
    const double dx = q[3 * got.second] - q[3 * got.first];
    const double dy = q[3 * got.second + 1] - q[3 * got.first + 1];
    if (dx * dx + dy * dy != 0) __builtin_trap();
  }
  if (want.first < 0 && (got.first != -1 || got.second != -1)) __builtin_trap();
  return 0;
}
