#include "engine/trajectory_sampling.h"

#include <cmath>

namespace guk {

double SampleTime(const TrajectoryWindow& window, long k) {
  if (window.samples == 1) return window.from;
  // The last sample is `to` itself, not from + (samples − 1)·step rounded.
  if (k == window.samples - 1) return window.to;
  return window.from + (window.to - window.from) * static_cast<double>(k) / (window.samples - 1);
}

std::variant<TrajectorySamples, NonFiniteSample> SampleTrajectory(const Model& model,
                                                                  const TrajectoryWindow& window) {
  const bool reference = model.leader_mode == LeaderMode::kReference;
  const std::size_t entries = 3 * static_cast<std::size_t>(model.references.followers());
  std::vector<double> h(entries), h_dot(entries), h_ddot(entries);
  Jet leader_ref[3];
  References::Scratch scratch;
  TrajectorySamples out;
  const auto samples = static_cast<std::size_t>(window.samples);
  out.t.reserve(samples);
  if (reference) out.leader.reserve(samples);
  if (window.formation) out.h.reserve(samples * entries);
  for (long k = 0; k < window.samples; ++k) {
    const double t = SampleTime(window, k);
    model.references.Evaluate(t, scratch, h.data(), h_dot.data(), h_ddot.data(), leader_ref);
    for (std::size_t c = 0; reference && c < 3; ++c) {
      if (!std::isfinite(leader_ref[c].v)) return NonFiniteSample{true, 0, c, t};
    }
    for (std::size_t j = 0; window.formation && j < entries; ++j) {
      if (!std::isfinite(h[j])) return NonFiniteSample{false, j / 3, j % 3, t};
    }
    out.t.push_back(t);
    if (reference) out.leader.push_back({leader_ref[0].v, leader_ref[1].v, leader_ref[2].v});
    if (window.formation) out.h.insert(out.h.end(), h.begin(), h.end());
  }
  return out;
}

}  // namespace guk
