#pragma once

// The closest pair of robots in the plane (x, y), O(n) on a uniform grid: the figure users ask
// for first after the formation error ("how close do they come?"). Frames only, never the
// right-hand side.

#include <limits>
#include <vector>

namespace guk {

struct ClosestPair {
  double distance = std::numeric_limits<double>::infinity();  // ∞ with fewer than two robots
  int first = -1, second = -1;                                // robot ids, first < second
};

// Keeps its grid between calls, so that finding the pair of every frame does not allocate once
// the buffers have grown to the robot count.
class ClosestPairFinder {
 public:
  // q is stacked (x, y, θ) per robot, nodes robots. Exact (the same distance as comparing all
  // pairs). Cells are sized for about one robot each, so each robot is compared with the
  // robots of its own and the 8 neighbouring cells; when the nearest pair found that way is
  // farther apart than a cell, a second grid with cells of that distance settles it.
  ClosestPair Find(const double* q, int nodes);

 private:
  // The nearest pair among robots in the same or adjacent cells of size `cell`.
  ClosestPair Sweep(const double* q, int nodes, double x0, double y0, double cell, long columns,
                    long rows);

  std::vector<int> cell_start_;  // robots of cell c: order_[cell_start_[c] .. cell_start_[c+1])
  std::vector<int> order_;
  std::vector<long> cell_of_;
};

}  // namespace guk
