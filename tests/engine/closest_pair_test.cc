// The grid's closest pair against comparing every pair (the independent route), on spread,
// clustered, collinear, coincident and tied robots, and at 10⁵ robots against the known spacing;
// the work it does against the n(n − 1)/2 of all pairs, on layouts that fill their box and on
// curves that do not.

#include "engine/closest_pair.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/engine/closest_pair_all_pairs.h"

namespace guk {
namespace {

// Computed as the grid does (no std::hypot), so that equal means equal to the last bit.
double Distance(const std::vector<double>& q, int i, int j) {
  const double dx = q[3 * j] - q[3 * i], dy = q[3 * j + 1] - q[3 * i + 1];
  return std::sqrt(dx * dx + dy * dy);
}

std::vector<double> Stack(const std::vector<std::pair<double, double>>& points) {
  std::vector<double> q;
  for (const auto& [x, y] : points) q.insert(q.end(), {x, y, 0.0});
  return q;
}

// The finder names the distance and the pair that comparing all pairs in order names (at
// distance 0, a pair at 0); returns how many pairs it compared.
long ExpectAllPairsAnswer(ClosestPairFinder& finder, const std::vector<double>& q,
                          const std::string& where) {
  SCOPED_TRACE(where);
  const ClosestPair got = finder.Find(q.data(), static_cast<int>(q.size() / 3));
  const long compared = finder.pairs_compared();
  const ClosestPair want = testing::AllPairsClosest(q);
  EXPECT_EQ(got.distance, want.distance);
  if (want.distance > 0) {
    EXPECT_EQ(got.first, want.first);
    EXPECT_EQ(got.second, want.second);
  } else if (want.distance == 0) {
    // At 0 the pair named is one at 0 (closest_pair.h).
    EXPECT_LT(got.first, got.second);
    EXPECT_EQ(Distance(q, got.first, got.second), 0.0);
  }
  return compared;
}

TEST(ClosestPairTest, AgreesWithAllPairsOnRandomLayouts) {
  std::mt19937 rng(5);
  ClosestPairFinder finder;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 120;
    std::vector<std::pair<double, double>> points;
    std::normal_distribution<double> spread(0.0, 1.0 + trial % 7);
    std::uniform_int_distribution<int> cluster(0, trial % 4);
    for (int i = 0; i < n; ++i) {
      // Up to four clusters far apart, some layouts squashed onto a line.
      const double cx = 1000.0 * cluster(rng), x = cx + spread(rng);
      const double y = trial % 5 == 0 ? 0.0 : spread(rng) * (trial % 3 == 0 ? 1e-6 : 1.0);
      points.push_back({x, y});
    }
    ExpectAllPairsAnswer(finder, Stack(points), "trial " + std::to_string(trial));
  }
}

// Robots on whole-number points, numbered at random: many pairs at the closest distance, and the
// smallest (first, second) of them is named, as comparing all pairs in order names it.
TEST(ClosestPairTest, NamesTheSmallestOfTiedPairs) {
  std::mt19937 rng(11);
  ClosestPairFinder finder;
  for (int trial = 0; trial < 100; ++trial) {
    const int side = 2 + trial % 9;
    std::vector<std::pair<double, double>> points;
    for (int i = 0; i < side * side; ++i) points.push_back({i % side * 2.0, i / side * 3.0});
    std::shuffle(points.begin(), points.end(), rng);
    points.resize(points.size() - trial % 3);
    ExpectAllPairsAnswer(finder, Stack(points), "trial " + std::to_string(trial));
  }
}

TEST(ClosestPairTest, EdgeCases) {
  ClosestPairFinder finder;
  const std::vector<double> one = Stack({{1, 2}});
  EXPECT_EQ(finder.Find(one.data(), 1).first, -1);
  EXPECT_TRUE(std::isinf(finder.Find(one.data(), 1).distance));
  const std::vector<double> same = Stack({{3, 3}, {3, 3}, {3, 3}});
  EXPECT_EQ(finder.Find(same.data(), 3).distance, 0.0);
  const std::vector<double> duplicate = Stack({{0, 0}, {5, 5}, {9, 1}, {5, 5}});
  const ClosestPair d = finder.Find(duplicate.data(), 4);
  EXPECT_EQ(d.distance, 0.0);
  EXPECT_EQ(d.first, 1);
  EXPECT_EQ(d.second, 3);
  // A state turned NaN or infinite after robot 0 (the run fails at this frame): no pair, and
  // no grid cell or sort order computed from it, at the sizes of every branch.
  for (const int n : {5, 100, 5000}) {
    for (const double bad : {NAN, INFINITY}) {
      std::vector<double> q(3 * n, bad);
      q[0] = q[1] = 1.0;
      const ClosestPair none = finder.Find(q.data(), n);
      EXPECT_EQ(none.first, -1) << n << " " << bad;
      EXPECT_TRUE(std::isinf(none.distance)) << n << " " << bad;
    }
  }
  // Boxes at the ends of the doubles: sides of 10¹⁶⁰ (their product overflows) with one pair 1
  // apart, and robots a subnormal apart (the cells would underflow; every square is 0).
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> huge(0.0, 1e160);
  std::vector<std::pair<double, double>> far, tiny;
  for (int i = 0; i < 2000; ++i) {
    far.push_back({huge(rng), huge(rng)});
    tiny.push_back({i * 5e-324, (i % 7) * 5e-324});
  }
  far.push_back({far[700].first + 1.0, far[700].second});
  ExpectAllPairsAnswer(finder, Stack(far), "a box of 1e160");
  ExpectAllPairsAnswer(finder, Stack(tiny), "a box of subnormals");
  // Robots 2e-318 apart, each alone in a cell of a few subnormals, their squared distances 0.
  std::vector<std::pair<double, double>> sparse_subnormals;
  for (int i = 0; i < 70; ++i) sparse_subnormals.push_back({(i % 9) * 2e-318, (i / 9) * 2e-318});
  ExpectAllPairsAnswer(finder, Stack(sparse_subnormals), "subnormals a thousand cells apart");
  // One near-duplicate pair far from a spread crowd: a tiny true distance, a large box.
  std::vector<std::pair<double, double>> points;
  for (int i = 0; i < 200; ++i) points.push_back({i % 20 * 1.0, i / 20 * 1.0});
  points.push_back({1e6, 1e6});
  points.push_back({1e6, 1e6 + 1e-9});
  const std::vector<double> q = Stack(points);
  EXPECT_EQ(finder.Find(q.data(), static_cast<int>(points.size())).distance,
            testing::AllPairsClosest(q).distance);
}

TEST(ClosestPairTest, AHundredThousandRobotsOnACircleAndAGrid) {
  // 10⁵ robots evenly on a circle of radius 8: neighbours are 2R sin(π/n) apart.
  constexpr int kRobots = 100000;
  const double radius = 8.0;
  std::vector<double> q(3 * kRobots);
  for (int i = 0; i < kRobots; ++i) {
    const double phi = 2 * std::numbers::pi * i / kRobots;
    q[3 * i] = radius * std::sin(phi);
    q[3 * i + 1] = radius * std::cos(phi);
  }
  ClosestPairFinder finder;
  const ClosestPair circle = finder.Find(q.data(), kRobots);
  EXPECT_NEAR(circle.distance, 2 * radius * std::sin(std::numbers::pi / kRobots), 1e-12);
  EXPECT_EQ(std::abs(circle.second - circle.first) % (kRobots - 1) <= 1, true);

  // A 316 × 316 grid of spacing 0.5 with one robot nudged 0.1 towards its neighbour.
  const int side = 316;
  q.assign(3 * side * side, 0.0);
  for (int i = 0; i < side * side; ++i) {
    q[3 * i] = 0.5 * (i % side);
    q[3 * i + 1] = 0.5 * (i / side);
  }
  q[3 * 5000] += 0.1;
  const ClosestPair grid = finder.Find(q.data(), side * side);
  EXPECT_NEAR(grid.distance, 0.4, 1e-12);
  EXPECT_EQ(grid.first, 5000);
  EXPECT_EQ(grid.second, 5001);
}

// n robots evenly on a circle of radius r, robot i at angle 2π·slot(i)/n.
std::vector<double> Ring(int n, double radius, const std::vector<int>& slot) {
  std::vector<double> q(3 * n);
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * std::numbers::pi * slot[i] / n;
    q[3 * i] = radius * std::cos(phi);
    q[3 * i + 1] = radius * std::sin(phi);
  }
  return q;
}

// The work is O(n) whatever the layout: a few pair distances per robot, on a ring (where cells
// sized for the box hold about √n/3 robots each: 17 pairs a robot at n = 10³, 53 at 10⁴), numbered
// along it or at random, a line, a grid and a uniform cloud. Each layout is checked against all
// pairs.
TEST(ClosestPairTest, ComparesAFewPairsPerRobotOnCurvesAndInClouds) {
  constexpr int kRobots = 10000;
  constexpr long kPairsPerRobot = 12;
  std::mt19937 rng(3);
  std::vector<int> along(kRobots);
  for (int i = 0; i < kRobots; ++i) along[i] = i;
  std::vector<int> shuffled = along;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  std::vector<std::pair<std::string, std::vector<double>>> layouts;
  layouts.push_back({"ring", Ring(kRobots, 159.0, along)});
  layouts.push_back({"ring numbered at random", Ring(kRobots, 159.0, shuffled)});
  std::vector<std::pair<double, double>> line, grid, cloud;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < kRobots; ++i) {
    line.push_back({0.5 * shuffled[i], 2.0 + 1e-3 * unit(rng)});
    grid.push_back({i % 100 + 0.01 * unit(rng), i / 100 + 0.01 * unit(rng)});
    cloud.push_back({300 * unit(rng), 40 * unit(rng)});
  }
  layouts.push_back({"line", Stack(line)});
  layouts.push_back({"grid", Stack(grid)});
  layouts.push_back({"cloud", Stack(cloud)});
  ClosestPairFinder finder;
  for (const auto& [name, q] : layouts) {
    EXPECT_LE(ExpectAllPairsAnswer(finder, q, name), kPairsPerRobot * kRobots) << name;
  }
}

// Layouts no cell size separates go to divide and conquer, which is exact and O(n log n): many
// robots at a few points (the smallest pair at distance 0 named), and a tight cluster far from
// the rest, with and without ties. Comparing all pairs would be n/2 a robot; the grid did n/3.
TEST(ClosestPairTest, CrowdsAtOnePointAndClustersFarFromTheRestStayFast) {
  constexpr int kRobots = 3000;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> layouts(3);
  layouts[0].first = "robots at three points";
  layouts[1].first = "a cluster of 1e-6 and one robot far away";
  layouts[2].first = "a tied grid of 1e-9 and one robot far away";
  std::vector<int> slot(kRobots - 1);
  for (int i = 0; i < kRobots - 1; ++i) slot[i] = i;
  std::shuffle(slot.begin(), slot.end(), rng);
  for (int i = 0; i < kRobots; ++i) {
    // Robot 1 alone at (9, 9): the first pair at one point is (0, 3), not (1, …).
    layouts[0].second.push_back(i == 1 ? std::pair{9.0, 9.0} : std::pair{i % 3 * 1.0, 0.5});
  }
  for (int i = 0; i < kRobots - 1; ++i) {
    layouts[1].second.push_back({1e-6 * unit(rng), 1e-6 * unit(rng)});
    layouts[2].second.push_back({1e-9 * (slot[i] % 50), 1e-9 * (slot[i] / 50)});
  }
  layouts[1].second.push_back({1e6, 1e6});
  layouts[2].second.push_back({-1e6, 3e5});
  ClosestPairFinder finder;
  for (const auto& [name, points] : layouts) {
    EXPECT_LE(ExpectAllPairsAnswer(finder, Stack(points), name), 100L * kRobots) << name;
  }
}

}  // namespace
}  // namespace guk
