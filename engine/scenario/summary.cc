#include "engine/scenario/summary.h"
#include "engine/scenario/constraints.h"
#include "engine/scenario/diagnostics_json.h"

namespace guk {

namespace {

template <typename T>
nlohmann::json OrNull(const std::optional<T>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

// {limit, max_abs_applied, time_fraction: [per robot]}: what a torque limit did.
nlohmann::json SaturationJson(const SaturationSummary& summary) {
  const SaturationSummary* saturation = &summary;
  nlohmann::json fractions = nlohmann::json::array();
  for (const long above : saturation->frames_above) {
    fractions.push_back(saturation->frames > 0
                            ? static_cast<double>(above) / static_cast<double>(saturation->frames)
                            : 0.0);
  }
  return {{"limit", saturation->limit},
          {"max_abs_applied", saturation->max_abs_applied},
          {"time_fraction", std::move(fractions)}};
}

}  // namespace

nlohmann::json SummaryJson(const Simulation& simulation, const Diagnostics& diagnostics) {
  const SummaryAccumulator& m = simulation.metrics();
  nlohmann::json breach = nullptr;
  if (simulation.breach()) {
    breach = {{"t", simulation.breach()->t}, {"robot", simulation.breach()->robot}};
    // A constraint given as data is named; the box's breach keeps its two keys.
    if (!simulation.breach()->constraint.empty()) {
      breach["constraint"] = simulation.breach()->constraint;
    }
  }
  // {distance, t, robots: [i, j]}: the closest pair over all frames, at its first frame.
  nlohmann::json min_robot_distance = nullptr;
  if (m.min_robot_distance) {
    min_robot_distance = {{"distance", m.min_robot_distance->distance},
                          {"t", m.min_robot_distance->t},
                          {"robots", {m.min_robot_distance->first, m.min_robot_distance->second}}};
  }
  // The guards that fired during the run (each kind once, with how often and where).
  nlohmann::json warnings = nlohmann::json::array();
  for (std::size_t k = 0; k < kWarningKinds; ++k) {
    const auto kind = static_cast<WarningKind>(k);
    const WarningRecord& record = simulation.warnings()[kind];
    if (record.count == 0) continue;
    warnings.push_back({{"kind", WarningName(kind)},
                        {"count", record.count},
                        {"first", {{"t", record.first_t}, {"robot", record.first_robot}}},
                        {"last", {{"t", record.last_t}, {"robot", record.last_robot}}}});
  }
  nlohmann::json summary = {
      {"status", std::string(RunStatusName(simulation.status()))},
      {"t_end", simulation.frame().t},
      {"frames", simulation.frame().index + 1},
      {"steps", simulation.steps()},
      {"wall_s", simulation.wall_seconds()},
      {"final_e_norm", m.final_e_norm},
      {"max_e_norm", m.max_e_norm},
      {"final_e_norm_total", m.final_e_norm_total},
      {"max_e_norm_total", m.max_e_norm_total},
      {"settling_time", OrNull(m.settling.Value())},
      {"min_boundary_distance", OrNull(m.min_boundary_distance)},
      {"min_robot_distance", min_robot_distance},
      {"breach", breach},
      {"region_active_frames", m.region_active_frames},
      {"warnings", std::move(warnings)},
      {"max_unrealizable_force", OrNull(m.max_unrealizable_force)},
      {"max_abs_uce", m.max_abs_uce},
      {"max_abs_uci", m.max_abs_uci},
      {"error", simulation.failure().empty() ? nlohmann::json(nullptr)
                                             : nlohmann::json(simulation.failure())},
      {"engine_version", GUK_VERSION},
      {"diagnostics", ToJson(diagnostics)},
  };
  if (simulation.constraints() != nullptr) AddConstraintFigures(*simulation.constraints(), summary);
  if (m.saturation) summary["saturation"] = SaturationJson(*m.saturation);
  return summary;
}

}  // namespace guk
