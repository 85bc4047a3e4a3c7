#include "engine/closest_pair.h"

#include <algorithm>
#include <cmath>

namespace guk {

namespace {

// At most about this many cells per robot, whatever the cell size asked for.
constexpr double kMaxCellsPerRobot = 4.0;

}  // namespace

ClosestPair ClosestPairFinder::Find(const double* q, int nodes) {
  ClosestPair best;
  if (nodes < 2) return best;
  double x_lo = q[0], x_hi = q[0], y_lo = q[1], y_hi = q[1];
  for (int i = 1; i < nodes; ++i) {
    x_lo = std::min(x_lo, q[3 * i]);
    x_hi = std::max(x_hi, q[3 * i]);
    y_lo = std::min(y_lo, q[3 * i + 1]);
    y_hi = std::max(y_hi, q[3 * i + 1]);
  }
  const double w = x_hi - x_lo, h = y_hi - y_lo;
  if (!std::isfinite(w) || !std::isfinite(h)) return best;  // a NaN state: the run fails anyway
  if (w == 0 && h == 0) return {0.0, 0, 1};                 // all at one point

  // Cells of size c with (w/c + 1)(h/c + 1) ≈ n: about one robot per cell for spread robots,
  // and a line of robots (h = 0) gets n cells along it. u = 1/c solves
  // w h u² + (w + h) u + 1 − n = 0.
  const double n = nodes;
  const double u =
      w * h > 0 ? (-(w + h) + std::sqrt((w + h) * (w + h) + 4 * w * h * (n - 1))) / (2 * w * h)
                : (n - 1) / (w + h);
  double used = 0;  // the cell size of the last grid
  auto grid = [&](double cell) {
    // Capped so that a tiny cell (a near-duplicate pair far from the rest) cannot blow up the
    // cell count: with fewer, larger cells the sweep stays exact, only slower.
    double columns = std::floor(w / cell) + 1, rows = std::floor(h / cell) + 1;
    while (columns * rows > kMaxCellsPerRobot * n + 16) {
      cell *= 1.5;
      columns = std::floor(w / cell) + 1;
      rows = std::floor(h / cell) + 1;
    }
    used = cell;
    return Sweep(q, nodes, x_lo, y_lo, cell, static_cast<long>(columns), static_cast<long>(rows));
  };
  best = grid(1.0 / u);
  // A pair closer than a cell lies in the same or adjacent cells, so it was seen (the margin
  // covers the rounding of the cell index). Otherwise every pair is about a cell apart or more,
  // and on cells of the nearest distance seen (or of the whole box when none was seen) the
  // true pair lies in adjacent cells.
  constexpr double kMargin = 1e-9;
  if (!(best.distance < used * (1 - kMargin))) {
    best = grid((std::isfinite(best.distance) ? best.distance : std::max(w, h)) * (1 + kMargin));
  }
  return best;
}

ClosestPair ClosestPairFinder::Sweep(const double* q, int nodes, double x0, double y0, double cell,
                                     long columns, long rows) {
  // Counting sort of the robots by cell.
  const long cells = columns * rows;
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  cell_of_.resize(nodes);
  order_.resize(nodes);
  for (int i = 0; i < nodes; ++i) {
    const long cx = std::min(columns - 1, static_cast<long>((q[3 * i] - x0) / cell));
    const long cy = std::min(rows - 1, static_cast<long>((q[3 * i + 1] - y0) / cell));
    cell_of_[i] = cy * columns + cx;
    ++cell_start_[cell_of_[i] + 1];
  }
  for (long c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  {
    // Fill from each cell's start; cell_start_ is restored by shifting back afterwards.
    for (int i = 0; i < nodes; ++i) order_[cell_start_[cell_of_[i]]++] = i;
    for (long c = cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
    cell_start_[0] = 0;
  }

  ClosestPair best;
  double best_sq = best.distance;
  for (int i = 0; i < nodes; ++i) {
    const long cx = cell_of_[i] % columns, cy = cell_of_[i] / columns;
    const double xi = q[3 * i], yi = q[3 * i + 1];
    for (long ny = std::max(0L, cy - 1); ny <= std::min(rows - 1, cy + 1); ++ny) {
      for (long nx = std::max(0L, cx - 1); nx <= std::min(columns - 1, cx + 1); ++nx) {
        const long c = ny * columns + nx;
        for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
          const int j = order_[k];
          if (j <= i) continue;  // each pair once
          const double dx = q[3 * j] - xi, dy = q[3 * j + 1] - yi;
          const double d_sq = dx * dx + dy * dy;
          if (d_sq < best_sq ||
              (d_sq == best_sq && (i < best.first || (i == best.first && j < best.second)))) {
            best_sq = d_sq;
            best.first = i;
            best.second = j;
          }
        }
      }
    }
  }
  if (best.first >= 0) best.distance = std::sqrt(best_sq);
  return best;
}

}  // namespace guk
