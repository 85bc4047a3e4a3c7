// The members of the config structs of engine/scenario_config.h (kept apart from the JSON parser).

#include "engine/scenario_config.h"

#include <algorithm>
#include <cmath>

namespace guk {

long Scenario::frame_count() const {
  const double frames = std::floor(sim.t_end / sim.dt_out + 1e-9) + 1;
  if (!(frames >= 1)) return 0;
  return static_cast<long>(std::min(frames, 9e18));
}

long Scenario::controls_per_frame() const { return std::lround(sim.dt_out / sim.control_dt); }

}  // namespace guk
