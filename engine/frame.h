#pragma once

// One output frame: the state at t = k·dt_out with the derived values of DESIGN §5.

#include <limits>
#include <vector>

namespace guk {

struct RobotSample {
  double x = 0, y = 0, theta = 0;  // θ unwrapped
  double vx = 0, vy = 0, omega = 0;
  double ex = 0, ey = 0, etheta = 0;  // eᵢ of (34) (zero for the leader)
  double e_norm = 0;                  // ‖eᵢ‖
  double uce_r = 0, uce_l = 0;        // Uᶜᵉ: the equality tasks (levels 1 and 3)
  double uci_r = 0, uci_l = 0;        // Uᶜⁱ: the region (level 2)
  // With a torque limit: the wheel torques applied (each total clamped to the limit), and
  // whether a commanded one is above it.
  double ua_r = 0, ua_l = 0;
  bool saturated = false;
};

// A constraint given as data (engine/user_constraints.h) at one frame.
struct ConstraintSample {
  bool active = false;  // its rows act, held from this frame's time
  // Interval and separation: the smallest distance of g to its outer bound over the
  // constraint's robots or pairs, positive inside (∞ for a separation with no pair);
  // equality: |φ|.
  double value = 0;
};

struct Frame {
  long index = 0;
  double t = 0;
  bool region_active = false;  // the flag held from this frame's time
  std::vector<RobotSample> robots;
  double e_norm_total = 0;        // ‖e‖ = Σᵢ‖eᵢ‖
  double unrealizable_force = 0;  // ‖(I − PP⁺)Fᶜ‖ over all robots (wheels actuation)
  // The closest pair of robots in the plane at this frame (∞ and -1 with a single robot).
  double min_robot_distance = std::numeric_limits<double>::infinity();
  int closest_first = -1, closest_second = -1;  // its robot ids, first < second
  std::vector<ConstraintSample> constraints;    // in scenario order; empty without `constraints`
};

}  // namespace guk
