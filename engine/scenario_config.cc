// The members of the config structs of engine/scenario.h (kept apart from the JSON parser).

#include "engine/scenario.h"

#include <algorithm>
#include <cmath>

namespace guk {

bool operator==(const FormationConfig& a, const FormationConfig& b) {
  auto same_params = [](const NamedValue& x, const NamedValue& y) {
    return x.name == y.name && x.value == y.value;
  };
  auto same_lets = [](const NamedSource& x, const NamedSource& y) {
    return x.name == y.name && x.source == y.source;
  };
  return std::equal(a.params.begin(), a.params.end(), b.params.begin(), b.params.end(),
                    same_params) &&
         std::equal(a.lets.begin(), a.lets.end(), b.lets.begin(), b.lets.end(), same_lets) &&
         a.h == b.h;
}

long Scenario::frame_count() const {
  const double frames = std::floor(sim.t_end / sim.dt_out + 1e-9) + 1;
  if (!(frames >= 1)) return 0;
  return static_cast<long>(std::min(frames, 9e18));
}

long Scenario::controls_per_frame() const { return std::lround(sim.dt_out / sim.control_dt); }

}  // namespace guk
