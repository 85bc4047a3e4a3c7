#pragma once

// Whether the desired formation can fit the region at all: the extent of h(t) (the leader's
// h₀ = 0 included) sampled over the run, against the inner box. A formation wider than the box
// puts robots outside it whatever the gains, so a run with an enforced region presses against
// the barrier and breaches (a radius-8 circle in a 10 × 10 box left it at t = 1.84 s).

#include <string>
#include <vector>

#include "engine/scenario_config.h"

namespace guk {

struct FormationExtent {
  double width = 0, height = 0;      // the largest x and y spans of {0, h₁(t), …, hₙ(t)}
  double width_t = 0, height_t = 0;  // where they were seen
  int samples = 0;                   // instants evaluated
};

// Evaluations of hᵢ(t) (3 per follower and instant) the sampling may spend: all frames of a
// small scenario, at least t = 0 and t_end of a large one.
inline constexpr double kExtentEvaluationBudget = 2e6;

// Samples h at up to frame_count() frame instants, evenly spread, first and last included.
// The scenario must be valid (its expressions compile).
FormationExtent SampleFormationExtent(const Scenario& scenario);

// The warning for Diagnose, empty when the formation fits (or there is no region).
std::string FormationFitWarning(const Scenario& scenario);

}  // namespace guk
