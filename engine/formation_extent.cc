#include "engine/formation_extent.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

#include "engine/formation_reference.h"
#include "engine/frame_clock.h"
#include "engine/value_format.h"

namespace guk {

FormationExtent SampleFormationExtent(const Scenario& scenario) {
  FormationExtent out;
  const int followers = scenario.followers();
  // A scenario built in code may lack h (or not compile): nothing to sample then.
  const bool has_h = scenario.formation.generator ||
                     scenario.formation.h.size() == static_cast<std::size_t>(followers);
  if (followers < 1 || !has_h) return out;
  std::optional<References> references;
  try {
    references.emplace(scenario);
  } catch (const std::exception&) {
    return out;
  }
  std::vector<double> h(3 * static_cast<std::size_t>(followers)), h_dot(h.size()), h_ddot(h.size());
  References::Scratch scratch;

  const long frames = std::max(1L, scenario.frame_count());
  const long affordable =
      static_cast<long>(kExtentEvaluationBudget / (2.0 * static_cast<double>(followers)));
  const long samples = std::clamp(affordable, std::min(2L, frames), frames);
  const FrameClock clock(scenario.sim);
  for (long s = 0; s < samples; ++s) {
    const long k =
        samples == 1
            ? 0
            : std::lround(static_cast<double>(s) * (frames - 1) / static_cast<double>(samples - 1));
    const double t = clock.FrameTime(k);
    references->Evaluate(t, scratch, h.data(), h_dot.data(), h_ddot.data(), nullptr);
    double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;  // h₀ = 0: the leader's own place
    for (int i = 0; i < followers; ++i) {
      x_lo = std::min(x_lo, h[3 * i]);
      x_hi = std::max(x_hi, h[3 * i]);
      y_lo = std::min(y_lo, h[3 * i + 1]);
      y_hi = std::max(y_hi, h[3 * i + 1]);
    }
    if (x_hi - x_lo > out.width) {
      out.width = x_hi - x_lo;
      out.width_t = t;
    }
    if (y_hi - y_lo > out.height) {
      out.height = y_hi - y_lo;
      out.height_t = t;
    }
    ++out.samples;
  }
  return out;
}

namespace {

std::string Metres(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

}  // namespace

std::string FormationFitWarning(const Scenario& scenario) {
  if (!scenario.region) return "";
  const Box& inner = scenario.region->inner;
  const double box_width = inner.x_hi - inner.x_lo, box_height = inner.y_hi - inner.y_lo;
  const FormationExtent extent = SampleFormationExtent(scenario);
  const bool too_wide = extent.width > box_width, too_high = extent.height > box_height;
  if (!too_wide && !too_high) return "";
  std::string what;
  if (too_wide) {
    what = "is " + Metres(extent.width) + " m wide at t = " + FormatNumber(extent.width_t);
  }
  if (too_high) {
    what += std::string(too_wide ? " and " : "is ") + Metres(extent.height) +
            " m high at t = " + FormatNumber(extent.height_t);
  }
  return "the formation cannot fit the inner box " + FormatBox(inner) + " (" + Metres(box_width) +
         " × " + Metres(box_height) + " m): h(t), the leader included, " + what +
         (scenario.region->enforce
              ? "; robots will be pressed against the barrier and the run may breach"
              : "; robots will be outside it");
}

}  // namespace guk
