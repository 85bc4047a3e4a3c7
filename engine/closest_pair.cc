#include "engine/closest_pair.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numeric>

namespace guk {

namespace {

// A pair closer than a cell lies in the same or adjacent cells; the margin covers the rounding
// of the cell index, which stays below it while the box is at most 2²⁰ cells wide.
constexpr double kMargin = 1e-9;
// The smallest cell, as a fraction of the box's larger side.
constexpr int kMinCellExponent = -20;
// The smallest box side with a grid, 2⁻⁵⁰⁰: its smallest cell, 2⁻⁵²⁰, is wider than any two
// robots whose squared distance underflows to 0 (closer than 2⁻⁵³⁷).
const double kMinGridSide = std::ldexp(1.0, -500);
// A cell's key is row · 2²¹ + column (both below 2²⁰ + 2), sorted by digits of about log₂ n
// bits (4 to 11), so that a pass costs O(n) at any n.
constexpr int kColumnBits = 21;
constexpr int kMinDigitBits = 4;
constexpr int kMaxDigitBits = 11;
// Below this many robots all pairs are compared: fewer operations than building a grid.
constexpr int kAllPairsBelow = 24;
// A grid whose cells hold more robots than this many pairs a robot (Σ m² over cells of m robots)
// is left for divide and conquer: many robots at one point, or a tight cluster far from the
// rest, which no cell size separates.
constexpr long kCrowdedPairsPerRobot = 32;
// How many times the grid is rebuilt with smaller cells when robots sharing a cell are close.
constexpr int kMaxRefinements = 4;

double DistanceSquared(const double* q, int i, int j) {
  const double dx = q[3 * j] - q[3 * i], dy = q[3 * j + 1] - q[3 * i + 1];
  return dx * dx + dy * dy;
}

}  // namespace

ClosestPair ClosestPairFinder::Find(const double* q, int nodes) {
  pairs_compared_ = 0;
  if (nodes < 2) return {};
  double x_lo = q[0], x_hi = q[0], y_lo = q[1], y_hi = q[1];
  bool finite = true;  // std::min and std::max pass over a NaN, so each is checked
  for (int i = 0; i < nodes; ++i) {
    finite = finite && std::isfinite(q[3 * i]) && std::isfinite(q[3 * i + 1]);
    x_lo = std::min(x_lo, q[3 * i]);
    x_hi = std::max(x_hi, q[3 * i]);
    y_lo = std::min(y_lo, q[3 * i + 1]);
    y_hi = std::max(y_hi, q[3 * i + 1]);
  }
  const double w = x_hi - x_lo, h = y_hi - y_lo;
  // A NaN or infinite state (the run fails anyway) has no cell and no order to sort by.
  if (!finite || !std::isfinite(w) || !std::isfinite(h)) return {};
  if (w == 0 && h == 0) return {0.0, 0, 1};  // all at one point
  if (nodes < kAllPairsBelow) {
    Nearest nearest;
    for (int i = 0; i < nodes; ++i) {
      for (int j = i + 1; j < nodes; ++j) nearest.Offer(DistanceSquared(q, i, j), i, j);
    }
    pairs_compared_ = static_cast<long>(nodes) * (nodes - 1) / 2;
    return nearest.Result();
  }

  // The box's share per robot: cells of size c with (w/c + 1)(h/c + 1) ≈ n, about one robot
  // per cell for robots spread over the box (a line of robots, h = 0, gets n cells along it).
  // u = s/c solves w' h' u² + (w' + h') u + 1 − n = 0 for the sides w' = w/s, h' = h/s ≤ 1 (so
  // that w h cannot overflow).
  const double side = std::max(w, h);
  // A box so small that the squares of its distances underflow (below about 1e-162) has no
  // grid: a distance computed as 0 there can be many of its smallest cells wide.
  if (!(side >= kMinGridSide)) return DivideAndConquer(q, nodes);
  const double n = nodes, w1 = w / side, h1 = h / side;
  const double u =
      w1 * h1 > 0
          ? (-(w1 + h1) + std::sqrt((w1 + h1) * (w1 + h1) + 4 * w1 * h1 * (n - 1))) / (2 * w1 * h1)
          : (n - 1) / (w1 + h1);
  const double min_cell = std::ldexp(side, kMinCellExponent);

  // The distance of any pair bounds the closest one from above; a formation's robots are
  // usually numbered along it, so neighbours by id give a bound near the truth.
  double bound_sq = DistanceSquared(q, 0, 1);
  for (int i = 1; i + 1 < nodes; ++i) bound_sq = std::min(bound_sq, DistanceSquared(q, i, i + 1));
  pairs_compared_ += nodes - 1;
  // Slightly above the bound, so that a closest pair at exactly the bound passes the check below.
  auto above = [&](double distance) { return std::max(min_cell, distance * (1 + 3 * kMargin)); };
  double cell = std::min(side / u, above(std::sqrt(bound_sq)));

  // Robots that share a cell and are close call for smaller cells (robots numbered out of order
  // along a curve).
  Build(q, nodes, x_lo, y_lo, cell);
  for (int round = 0; round < kMaxRefinements; ++round) {
    const double within = NearestWithinCells();
    bound_sq = std::min(bound_sq, within * within);
    const double smaller = above(within);
    if (!(smaller < 0.5 * cell)) break;
    cell = smaller;
    Build(q, nodes, x_lo, y_lo, cell);
  }

  if (Crowded()) return DivideAndConquer(q, nodes);
  ClosestPair best = Sweep();
  // No pair closer than the cell was missed. Otherwise every pair is about a cell apart or
  // more, and on cells of the nearest distance known the true pair lies in adjacent cells.
  if (!(best.distance < cell * (1 - kMargin))) {
    const double known = std::min(best.distance, std::sqrt(bound_sq));
    Build(q, nodes, x_lo, y_lo, std::max(min_cell, known * (1 + kMargin)));
    if (Crowded()) return DivideAndConquer(q, nodes);
    best = Sweep();
  }
  return best;
}

void ClosestPairFinder::Build(const double* q, int nodes, double x0, double y0, double cell) {
  key_.resize(nodes);
  order_.resize(nodes);
  spare_key_.resize(nodes);
  spare_order_.resize(nodes);
  std::uint64_t varies = 0;  // the key bits that differ between robots
  for (int i = 0; i < nodes; ++i) {
    const auto column = static_cast<std::uint64_t>((q[3 * i] - x0) / cell);
    const auto row = static_cast<std::uint64_t>((q[3 * i + 1] - y0) / cell);
    key_[i] = row << kColumnBits | column;
    order_[i] = i;
    varies |= key_[i] ^ key_[0];
  }
  // Least significant digit first radix sort: stable, so each cell keeps its robots in id
  // order. A digit all robots share is skipped (the high rows and columns of a small grid).
  const int digit_bits = std::clamp(static_cast<int>(std::bit_width(static_cast<unsigned>(nodes))),
                                    kMinDigitBits, kMaxDigitBits);
  const std::uint64_t digit_mask = (std::uint64_t{1} << digit_bits) - 1;
  for (int shift = 0; shift < 2 * kColumnBits; shift += digit_bits) {
    if (((varies >> shift) & digit_mask) == 0) continue;
    std::array<int, (1 << kMaxDigitBits) + 1> start;
    const auto digits = static_cast<std::size_t>(digit_mask) + 1;
    std::fill_n(start.begin(), digits + 1, 0);
    for (int k = 0; k < nodes; ++k) ++start[((key_[k] >> shift) & digit_mask) + 1];
    for (std::size_t d = 1; d <= digits; ++d) start[d] += start[d - 1];
    for (int k = 0; k < nodes; ++k) {
      const int to = start[(key_[k] >> shift) & digit_mask]++;
      spare_key_[to] = key_[k];
      spare_order_[to] = order_[k];
    }
    key_.swap(spare_key_);
    order_.swap(spare_order_);
  }
  x_.resize(nodes);
  y_.resize(nodes);
  cell_start_.clear();
  for (int k = 0; k < nodes; ++k) {
    x_[k] = q[3 * order_[k]];
    y_[k] = q[3 * order_[k] + 1];
    if (k == 0 || key_[k] != key_[k - 1]) cell_start_.push_back(k);
  }
  cell_start_.push_back(nodes);
}

double ClosestPairFinder::NearestWithinCells() {
  double nearest_sq = INFINITY;
  for (std::size_t k = 0; k + 1 < key_.size(); ++k) {
    if (key_[k] != key_[k + 1]) continue;
    const double dx = x_[k + 1] - x_[k], dy = y_[k + 1] - y_[k];
    nearest_sq = std::min(nearest_sq, dx * dx + dy * dy);
    ++pairs_compared_;
  }
  return std::sqrt(nearest_sq);
}

ClosestPair ClosestPairFinder::Sweep() {
  Nearest nearest;
  // Robots k and l in cell order.
  auto consider = [&](int k, int l) {
    const double dx = x_[l] - x_[k], dy = y_[l] - y_[k];
    // As comparing all pairs computes it, to the bit.
    nearest.Offer(dx * dx + dy * dy, order_[k], order_[l]);
  };
  auto pair_cells = [&](int c, int d) {
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      for (int l = cell_start_[d]; l < cell_start_[d + 1]; ++l) consider(k, l);
    }
    pairs_compared_ += static_cast<long>(cell_start_[c + 1] - cell_start_[c]) *
                       (cell_start_[d + 1] - cell_start_[d]);
  };
  // Each pair of cells once: a cell with itself, the next one in its row and the three above
  // it. Those three start at the first cell at or after (row + 1, column − 1), which only moves
  // forward as the cells do.
  const int cells = static_cast<int>(cell_start_.size()) - 1;
  auto key_of = [&](int c) { return key_[cell_start_[c]]; };
  constexpr std::uint64_t kRow = std::uint64_t{1} << kColumnBits;
  int above = 0;
  for (int c = 0; c < cells; ++c) {
    const std::uint64_t key = key_of(c);
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      for (int l = k + 1; l < cell_start_[c + 1]; ++l) consider(k, l);
    }
    const long size = cell_start_[c + 1] - cell_start_[c];
    pairs_compared_ += size * (size - 1) / 2;
    if (c + 1 < cells && key_of(c + 1) == key + 1) pair_cells(c, c + 1);
    const bool first_column = (key & (kRow - 1)) == 0;
    const std::uint64_t lowest = key + kRow - (first_column ? 0 : 1), highest = key + kRow + 1;
    while (above < cells && key_of(above) < lowest) ++above;
    for (int d = above; d < cells && key_of(d) <= highest; ++d) pair_cells(c, d);
  }
  return nearest.Result();
}

void ClosestPairFinder::PairsWithin(const double* q, int nodes, double radius,
                                    std::vector<std::pair<int, int>>& pairs) {
  pairs.clear();
  pairs_compared_ = 0;
  if (nodes < 2 || !(radius > 0)) return;
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  for (int i = 0; i < nodes; ++i) {
    if (!std::isfinite(q[3 * i]) || !std::isfinite(q[3 * i + 1])) return;
    x_lo = std::min(x_lo, q[3 * i]);
    x_hi = std::max(x_hi, q[3 * i]);
    y_lo = std::min(y_lo, q[3 * i + 1]);
    y_hi = std::max(y_hi, q[3 * i + 1]);
  }
  const double side = std::max(x_hi - x_lo, y_hi - y_lo);
  if (!std::isfinite(side)) return;
  const double radius_sq = radius * radius;
  const auto offer = [&](int a, int b, double dx, double dy) {
    ++pairs_compared_;
    if (dx * dx + dy * dy < radius_sq) pairs.emplace_back(std::min(a, b), std::max(a, b));
  };
  if (nodes < kAllPairsBelow) {
    for (int i = 0; i < nodes; ++i) {
      for (int j = i + 1; j < nodes; ++j) {
        offer(i, j, q[3 * j] - q[3 * i], q[3 * j + 1] - q[3 * i + 1]);
      }
    }
    return;
  }
  // Cells no narrower than the radius (with the rounding margin) nor than 2⁻²⁰ of the box.
  Build(q, nodes, x_lo, y_lo,
        std::max(radius * (1 + 3 * kMargin), std::ldexp(side, kMinCellExponent)));
  const int cells = static_cast<int>(cell_start_.size()) - 1;
  auto key_of = [&](int c) { return key_[cell_start_[c]]; };
  auto pair_cells = [&](int c, int d) {
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      for (int l = cell_start_[d]; l < cell_start_[d + 1]; ++l) {
        offer(order_[k], order_[l], x_[l] - x_[k], y_[l] - y_[k]);
      }
    }
  };
  // Each pair of cells once, as in Sweep: a cell with itself, the next in its row, three above.
  constexpr std::uint64_t kRow = std::uint64_t{1} << kColumnBits;
  int above = 0;
  for (int c = 0; c < cells; ++c) {
    const std::uint64_t key = key_of(c);
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      for (int l = k + 1; l < cell_start_[c + 1]; ++l) {
        offer(order_[k], order_[l], x_[l] - x_[k], y_[l] - y_[k]);
      }
    }
    if (c + 1 < cells && key_of(c + 1) == key + 1) pair_cells(c, c + 1);
    const bool first_column = (key & (kRow - 1)) == 0;
    const std::uint64_t lowest = key + kRow - (first_column ? 0 : 1), highest = key + kRow + 1;
    while (above < cells && key_of(above) < lowest) ++above;
    for (int d = above; d < cells && key_of(d) <= highest; ++d) pair_cells(c, d);
  }
  std::sort(pairs.begin(), pairs.end());
}

bool ClosestPairFinder::Crowded() const {
  const long limit = kCrowdedPairsPerRobot * static_cast<long>(key_.size());
  long pairs = 0;
  for (std::size_t c = 0; c + 1 < cell_start_.size(); ++c) {
    const long size = cell_start_[c + 1] - cell_start_[c];
    pairs += size * size;
    if (pairs > limit) return true;
  }
  return false;
}

void ClosestPairFinder::Nearest::Offer(double d_sq, int a, int b) {
  if (d_sq > distance_sq) return;
  const int i = std::min(a, b), j = std::max(a, b);
  if (d_sq < distance_sq || i < pair.first || (i == pair.first && j < pair.second)) {
    distance_sq = d_sq;
    pair.first = i;
    pair.second = j;
  }
}

ClosestPair ClosestPairFinder::Nearest::Result() const {
  ClosestPair result = pair;
  if (result.first >= 0) result.distance = std::sqrt(distance_sq);
  return result;
}

void ClosestPairFinder::Consider(int a, int b) {
  ++pairs_compared_;
  nearest_.Offer(DistanceSquared(q_, std::min(a, b), std::max(a, b)), a, b);
}

ClosestPair ClosestPairFinder::DivideAndConquer(const double* q, int nodes) {
  q_ = q;
  auto x = [q](int i) { return q[3 * i]; };
  auto y = [q](int i) { return q[3 * i + 1]; };
  by_x_.resize(nodes);
  std::iota(by_x_.begin(), by_x_.end(), 0);
  std::sort(by_x_.begin(), by_x_.end(), [&](int a, int b) {
    if (x(a) != x(b)) return x(a) < x(b);
    if (y(a) != y(b)) return y(a) < y(b);
    return a < b;
  });
  // Robots at one point: the distance is 0, and the pair named is the smallest of the two
  // smallest ids at each point (they follow each other in this order).
  nearest_ = {};
  for (int k = 0; k + 1 < nodes; ++k) {
    const int i = by_x_[k], j = by_x_[k + 1];
    const bool first_two = x(i) == x(j) && y(i) == y(j) &&
                           (k == 0 || x(by_x_[k - 1]) != x(i) || y(by_x_[k - 1]) != y(i));
    if (first_two) nearest_.Offer(0.0, i, j);
  }
  pairs_compared_ += nodes - 1;
  if (nearest_.pair.first >= 0) return nearest_.Result();
  // All robots apart, so a strip holds a few robots per robot whatever the ties (a packing
  // bound): Shamos' divide and conquer, O(n log n).
  merged_.resize(nodes);
  strip_.resize(nodes);
  Solve(0, nodes);
  return nearest_.Result();
}

void ClosestPairFinder::Solve(int lo, int hi) {
  // At distance 0 nothing is closer, and robots all within a square that underflows (closer than
  // about 1e-162) would be so many ties: the search stops at the first.
  if (nearest_.distance_sq == 0) return;
  const double* q = q_;
  auto by_y = [q](int a, int b) { return q[3 * a + 1] < q[3 * b + 1]; };
  if (hi - lo <= 3) {
    for (int a = lo; a < hi; ++a) {
      for (int b = a + 1; b < hi; ++b) Consider(by_x_[a], by_x_[b]);
    }
    std::sort(by_x_.begin() + lo, by_x_.begin() + hi, by_y);
    return;
  }
  // Split at the middle robot by x; each half comes back sorted by y.
  const int mid = lo + (hi - lo) / 2;
  const double x_mid = q[3 * by_x_[mid]];
  Solve(lo, mid);
  Solve(mid, hi);
  if (nearest_.distance_sq == 0) return;
  std::merge(by_x_.begin() + lo, by_x_.begin() + mid, by_x_.begin() + mid, by_x_.begin() + hi,
             merged_.begin() + lo, by_y);
  std::copy(merged_.begin() + lo, merged_.begin() + hi, by_x_.begin() + lo);
  // A pair across the split at most the best distance apart (ties included) lies in the strip
  // of that half-width around it, and within it at most that far apart in y.
  int count = 0;
  for (int k = lo; k < hi; ++k) {
    const double dx = q[3 * by_x_[k]] - x_mid;
    if (dx * dx <= nearest_.distance_sq) strip_[count++] = by_x_[k];
  }
  for (int a = 0; a < count && nearest_.distance_sq > 0; ++a) {
    for (int b = a + 1; b < count; ++b) {
      const double dy = q[3 * strip_[b] + 1] - q[3 * strip_[a] + 1];
      if (dy * dy > nearest_.distance_sq) break;
      Consider(strip_[a], strip_[b]);
    }
  }
}

}  // namespace guk
