#pragma once

// Per-frame metrics (formation error from differences, torques) and the run summary.

#include <optional>
#include <string>
#include <vector>

#include "engine/frame.h"
#include "engine/model.h"
#include "engine/settling_time.h"
#include "engine/workspace.h"

namespace guk {

// eᵢ = Σⱼ āᵢⱼ[(qᵢ − qⱼ) − (hᵢ − hⱼ)] (34) with the leader as j = 0. Computed from
// differences, so a common motion of all robots (the region's) cancels exactly. ws.h must hold
// h(t). Writes ex, ey, etheta, e_norm of every robot and the frame's total.
void CalcFormationError(const Model& model, const double* q, const Workspace& ws, Frame& frame);

// Uᶜᵉ = P⁺M(aᶜᵉ + aᴸ) and Uᶜⁱ = P⁺M aᶜⁱ per robot from the stack in ws, and with wheels
// actuation ‖(I − PP⁺)Fᶜ‖.
void CalcTorques(const Model& model, const double* q, const Workspace& ws, Frame& frame);

struct Breach {
  double t = 0;
  int robot = 0;
  std::string constraint;  // the constraint given as data whose outer bound it is; empty: the box
};

// Folds frames into the summary of DESIGN §2 and §5.
class SummaryAccumulator {
 public:
  SummaryAccumulator(const Model& model, const Controls& controls);
  void Add(const Frame& frame, const Controls& controls);

  std::vector<double> final_e_norm;  // per follower, at the last frame
  std::vector<double> max_e_norm;    // per follower, over all frames
  double final_e_norm_total = 0;     // at the last frame
  double max_e_norm_total = 0;
  std::optional<double> min_boundary_distance;  // outer box, positive inside
  // The closest two robots came over all frames: the first frame of the smallest distance.
  struct RobotDistance {
    double distance = 0;
    double t = 0;
    int first = -1, second = -1;
  };
  std::optional<RobotDistance> min_robot_distance;  // none with a single robot
  std::optional<double> max_unrealizable_force;
  long region_active_frames = 0;
  double max_abs_uce = 0;  // peak |Uᶜᵉ| over robots, wheels and frames (sweep summaries)
  double max_abs_uci = 0;  // peak |Uᶜⁱ|
  // First t after which ‖e‖ stays below 1e-3 of its peak; nullopt if it never does.
  SettlingTime settling;
  std::optional<SaturationSummary> saturation;  // with a torque limit (engine/plant.h)
};

}  // namespace guk
