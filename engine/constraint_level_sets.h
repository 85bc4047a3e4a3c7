#pragma once

// The bounds of the interval constraints that are regions in the plane, as the dashboard and the
// Foxglove scene draw them: for a constraint whose g depends on the evaluated robot's x and y
// (and t) only, the curves g(x, y, t) = bound for each finite outer and inner bound, sampled on
// a grid with the engine's own compiled g and traced by marching squares into line segments.
// g of a robot's own position only: an interval on θ or on another robot is no region.

#include <array>
#include <string>
#include <vector>

#include "engine/scenario_config.h"

namespace guk {

// The rectangle [x0, x1] × [y0, y1] sampled at nx × ny points (nx, ny ≥ 2), corners included.
struct PlaneGrid {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  int nx = 2, ny = 2;
};

// One bound's curve: segments [x_a, y_a, x_b, y_b], where g crosses the bound between grid points
// (linearly interpolated along each cell edge).
struct LevelSetCurve {
  std::string bound;  // "outer" or "inner"
  double level = 0;   // the bound's value
  std::vector<std::array<double, 4>> segments;
};

struct ConstraintLevelSet {
  int constraint = 0;  // index in the scenario's constraints
  std::string name;
  std::vector<LevelSetCurve> curves;  // the finite bounds: outer lower, outer upper, inner …
};

// Whether interval constraint `config` is a region in the plane (its g reads only its robot's x
// and y, and t). Throws ExprError when g does not compile (the scenario reader reports it first).
bool IsPlaneRegion(const Scenario& scenario, const ConstraintConfig& config);

// Whether some constraint that IsPlaneRegion has a g that names t or a formation let (the only
// names that change with time): its level sets must be traced anew at each t.
bool LevelSetsMove(const Scenario& scenario);

// The level sets at time t of every constraint that IsPlaneRegion, in scenario order. A grid point
// where g is not finite crosses no bound.
std::vector<ConstraintLevelSet> SampleConstraintLevelSets(const Scenario& scenario, double t,
                                                          const PlaneGrid& grid);

}  // namespace guk
