#pragma once

// The leader's reference q₀ʳ(t) and the formation offsets hᵢ(t) of a model sampled over a time
// window, with the model's own compiled expressions (References::Evaluate), so that what a page
// draws is exactly what the engine tracks. POST /api/scenarios/trajectory answers with these.

#include <array>
#include <cstddef>
#include <variant>
#include <vector>

#include "engine/model.h"

namespace guk {

// `samples` times from `from` to `to`: from + (to − from)·k/(samples − 1), the last one `to`
// itself (a single sample is `from`). The caller checks to ≥ from, samples ≥ 1 and that the
// window's width times samples − 1 is finite.
struct TrajectoryWindow {
  double from = 0;
  double to = 0;
  long samples = 1;
  bool formation = true;  // sample h₁..hₙ too
};

struct TrajectorySamples {
  std::vector<double> t;                      // (samples)
  std::vector<std::array<double, 3>> leader;  // q₀ʳ (samples), empty in network mode
  std::vector<double> h;  // h₁..hₙ (samples × 3n, robot-major (x, y, θ)), empty without formation
};

// The first sampled value that is not finite: q₀ʳ's column, or follower `row`'s (0-based) column
// of h, at t.
struct NonFiniteSample {
  bool leader = false;
  std::size_t row = 0;
  std::size_t column = 0;
  double t = 0;
};

// The time of sample k of the window.
double SampleTime(const TrajectoryWindow& window, long k);

std::variant<TrajectorySamples, NonFiniteSample> SampleTrajectory(const Model& model,
                                                                  const TrajectoryWindow& window);

}  // namespace guk
