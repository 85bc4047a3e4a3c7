#pragma once

// The ring run of issue 11 item 11 (BM_RingRun, PlanarErrorChecker's ring test): followers start
// on a circle, 0.5 m inside their circle formation rotating at w = 0.05 rad/s, over a ring
// topology, for 2 s of simulated time with frames every 0.1 s.

#include <numbers>

#include <nlohmann/json.hpp>

namespace guk::test_support {

// The radius of a circle of this many robots 1 m apart.
inline double OneMetreSpacing(int robots) { return robots / (2 * std::numbers::pi); }

inline nlohmann::json RingScenario(int followers, double radius) {
  return {{"version", 1},
          {"robots",
           {{"initial",
             {{"generator", {{"kind", "circle"}, {"followers", followers}, {"radius", radius}}}}}}},
          {"topology", {{"generator", {{"kind", "ring"}}}}},
          {"formation",
           {{"params", {{"w", 0.05}}},
            {"h",
             {{"generator",
               {{"kind", "circle"}, {"radius", radius + 0.5}, {"angular_velocity", "w"}}}}}}},
          {"gains", {{"alpha", 2}, {"beta", 1}}},
          {"sim", {{"t_end", 2}, {"dt_out", 0.1}}}};
}

}  // namespace guk::test_support
