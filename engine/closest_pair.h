#pragma once

// The closest pair of robots in the plane (x, y), O(n) on a grid of the occupied cells (O(n log n)
// where no cell size separates the robots): the figure users ask for first after the formation
// error ("how close do they come?"). Frames only, never the right-hand side.

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace guk {

struct ClosestPair {
  double distance = std::numeric_limits<double>::infinity();  // ∞ with fewer than two robots
  // Robot ids, first < second. On a tie at a distance above 0, the smallest such pair; at 0 (robots
  // at one point, or so close that the square of their distance underflows), a pair at 0.
  int first = -1, second = -1;
};

// Keeps its grid between calls, so that finding the pair of every frame does not allocate once
// the buffers have grown to the robot count.
class ClosestPairFinder {
 public:
  // q is stacked (x, y, θ) per robot, nodes robots. Exact: the distance comparing all pairs
  // gives, and its pair (ClosestPair says which on a tie). Each robot is compared with the robots
  // of its own and the neighbouring cells of a grid that keeps only its occupied cells, so the
  // cells can be as small as the robots are close: robots on a curve (a ring, a line) fill few
  // cells of their bounding box, and cells sized for the box would each hold many of them (√n/3 on
  // a ring). The cell is the smaller of the box's share per robot and the nearest distance between
  // robots that are neighbours by id or share a cell; when the pair found is farther apart than
  // a cell, a grid with cells of that distance settles it. Cells that stay crowded (robots at
  // one point, a tight cluster far from the rest) are left to divide and conquer, O(n log n).
  // No pair (distance ∞, ids −1) when a coordinate or a side of the bounding box is not finite.
  ClosestPair Find(const double* q, int nodes);

  // Every pair (first < second, sorted) of the robots closer than `radius` in the plane, into
  // pairs; O(n + pairs) on a grid of cells at least `radius` wide (a pair that close lies in the
  // same or adjacent cells). Robots with a coordinate that is not finite are left out.
  void PairsWithin(const double* q, int nodes, double radius,
                   std::vector<std::pair<int, int>>& pairs);

  // How many pair distances the last Find computed: the work the grid saved (all pairs would
  // be n(n − 1)/2), for the tests and benchmarks.
  long pairs_compared() const { return pairs_compared_; }

 private:
  // Sorts the robots by their cell of size `cell` (origin x0, y0): row by row, then by column,
  // each cell's robots in id order.
  void Build(const double* q, int nodes, double x0, double y0, double cell);
  // The nearest distance between robots that follow each other in a cell.
  double NearestWithinCells();
  // The nearest pair among robots in the same or adjacent cells.
  ClosestPair Sweep();
  // Whether the cells hold so many robots that Sweep would compare many pairs a robot.
  bool Crowded() const;
  // Exact in O(n log n) whatever the layout: robots at one point first, then Shamos' divide
  // and conquer (Solve: the robots by_x_[lo .. hi), left sorted by y).
  ClosestPair DivideAndConquer(const double* q, int nodes);
  void Solve(int lo, int hi);
  // Compares robots a and b (ids) against nearest_.
  void Consider(int a, int b);

  // The nearest pair offered so far, a tie going to the smaller (first, second).
  struct Nearest {
    double distance_sq = std::numeric_limits<double>::infinity();
    ClosestPair pair;
    void Offer(double d_sq, int a, int b);
    ClosestPair Result() const;  // with the distance, √distance_sq
  };

  // Robot k in cell order: its id, cell key (row · 2²¹ + column), x and y.
  std::vector<int> order_;
  std::vector<std::uint64_t> key_;
  std::vector<double> x_, y_;
  std::vector<int> spare_order_;  // the radix sort's other buffers
  std::vector<std::uint64_t> spare_key_;
  // The occupied cells in key order: cell c holds robots cell_start_[c] .. cell_start_[c+1).
  std::vector<int> cell_start_;
  // Divide and conquer: the robots by x, then by y within each half; merge and strip buffers.
  const double* q_ = nullptr;
  std::vector<int> by_x_, merged_, strip_;
  Nearest nearest_;
  long pairs_compared_ = 0;
};

}  // namespace guk
