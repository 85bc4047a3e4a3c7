#pragma once

// The one definition of where a robot is with respect to the region's boxes. "Inside the outer
// box" is strict: on the boundary ξ = tan(±π/2) of (45) is infinite, so a robot there has left.
// Used by the scenario check of the initial state, the diagnostics, the tan-wrap guard of the
// right-hand side, the breach of a frame, the boundary distance and a live `set`.

#include <optional>
#include <string>

#include "engine/scenario_config.h"

namespace guk {

inline bool InsideOuterBox(const Box& outer, double x, double y) {
  return outer.x_lo < x && x < outer.x_hi && outer.y_lo < y && y < outer.y_hi;
}

// The signed distance to the outer box's nearest side: positive inside, ≤ 0 outside.
inline double OuterBoxDistance(const Box& outer, double x, double y) {
  const double dx = x - outer.x_lo < outer.x_hi - x ? x - outer.x_lo : outer.x_hi - x;
  const double dy = y - outer.y_lo < outer.y_hi - y ? y - outer.y_lo : outer.y_hi - y;
  return dx < dy ? dx : dy;
}

// The lowest robot id of a stacked q ((x, y, θ) per robot, nodes robots) that is not inside
// the outer box, or -1 when all are.
int FirstRobotOutsideOuterBox(const Box& outer, const double* q, int nodes);

// Why an enforced region cannot take over robots at q: "robot 3 is at (x, y), not strictly
// inside the outer box x∈[…], y∈[…]". nullopt when it can (or when it is not enforced).
std::optional<std::string> RegionMisfit(const RegionConfig& region, const double* q, int nodes);

}  // namespace guk
