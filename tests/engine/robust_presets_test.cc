// The presets of the non-ideal robots (engine/presets/robust-*.json, paper-fig6-delay.json,
// switching-graph.json): each one's description is a claim about its run, checked here from
// the samples against the ideal preset it departs from.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/summary.h"
#include "engine/simulation.h"

namespace guk {
namespace {

using nlohmann::json;

struct RunOutput {
  std::vector<double> t, e_norm_total;
  double max_abs_applied = 0;  // over frames, robots and wheels (ua), with a torque limit
  json summary;
  RunStatus status = RunStatus::kRunning;
};

RunOutput RunPreset(const json& doc) {
  ParseResult parsed = ParseScenario(doc);
  EXPECT_TRUE(parsed.scenario.has_value());
  Simulation simulation(*parsed.scenario);
  RunOutput out;
  const auto record = [&] {
    out.t.push_back(simulation.frame().t);
    out.e_norm_total.push_back(simulation.frame().e_norm_total);
    for (const RobotSample& r : simulation.frame().robots) {
      out.max_abs_applied = std::max({out.max_abs_applied, std::abs(r.ua_r), std::abs(r.ua_l)});
    }
  };
  record();
  while (simulation.Advance()) record();
  out.status = simulation.status();
  out.summary = SummaryJson(simulation, Diagnose(*parsed.scenario));
  return out;
}

json Preset(const char* name) {
  const auto doc = FindPreset(name);
  EXPECT_TRUE(doc.has_value()) << name;
  return doc.value_or(json::object());
}

// The last frame time with ‖e‖ at or above 5 % of the run's peak (defined also when a floor
// stays above the engine's 1e-3 of the peak).
double BandSettlingTime(const RunOutput& run) {
  const double peak = *std::max_element(run.e_norm_total.begin(), run.e_norm_total.end());
  double last = run.t.front();
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    if (run.e_norm_total[k] >= 0.05 * peak) last = run.t[k];
  }
  return last;
}

// √(mean ‖e‖²) over the frames of the run's last half.
double LastHalfRms(const RunOutput& run) {
  double sum = 0;
  long count = 0;
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    if (run.t[k] < 0.5 * run.t.back()) continue;
    sum += run.e_norm_total[k] * run.e_norm_total[k];
    ++count;
  }
  return std::sqrt(sum / static_cast<double>(count));
}

// Each preset is paper-fig6 (or paper-fig3) with one key added.
TEST(RobustPresetsTest, EachPresetIsItsIdealPresetWithOneEffectAdded) {
  const auto without = [](json doc, const std::vector<std::string>& keys) {
    for (const char* k : {"name", "title", "description"}) doc.erase(k);
    for (const std::string& key : keys) doc.erase(key);
    return doc;
  };
  const json fig6 = without(Preset("paper-fig6"), {});
  EXPECT_EQ(without(Preset("robust-mass"), {"plant"}), fig6);
  EXPECT_EQ(without(Preset("robust-noise"), {"sensing"}), fig6);
  EXPECT_EQ(without(Preset("paper-fig6-delay"), {"sensing"}), fig6);
  json saturation = without(Preset("robust-saturation"), {"actuation"});
  EXPECT_EQ(saturation["sim"]["actuation"], "wheels");
  saturation["sim"]["actuation"] = "ideal";
  EXPECT_EQ(saturation, fig6);
  json switching = Preset("switching-graph");
  EXPECT_EQ(switching["topology"]["leader"][0]["active"], "t < 100 || t > 150");
  switching["topology"]["leader"][0].erase("active");
  EXPECT_EQ(without(switching, {}), without(Preset("paper-fig3"), {}));
}

TEST(RobustPresetsTest, RobustMassSettlesWithinAFifthOfFig6sTimeAndKeepsTheRegion) {
  const RunOutput ideal = RunPreset(Preset("paper-fig6"));
  const RunOutput heavy = RunPreset(Preset("robust-mass"));
  ASSERT_EQ(heavy.status, RunStatus::kCompleted);
  EXPECT_NE(heavy.e_norm_total, ideal.e_norm_total);
  EXPECT_NEAR(BandSettlingTime(heavy), BandSettlingTime(ideal), 0.2 * BandSettlingTime(ideal));
  EXPECT_GT(heavy.summary["min_boundary_distance"].get<double>(), 0.0);
  EXPECT_TRUE(heavy.summary["breach"].is_null());
}

TEST(RobustPresetsTest, RobustNoiseLeavesANoiseFloorWhereFig6Converges) {
  const RunOutput ideal = RunPreset(Preset("paper-fig6"));
  const RunOutput noisy = RunPreset(Preset("robust-noise"));
  ASSERT_EQ(noisy.status, RunStatus::kCompleted);
  EXPECT_GT(LastHalfRms(noisy), 10 * LastHalfRms(ideal));  // measured 0.0138 against 3.6e-4
  EXPECT_GT(LastHalfRms(noisy), 1e-3);
  // A floor, not a divergence: far below the initial transient's peak.
  EXPECT_LT(LastHalfRms(noisy), 0.05 * noisy.summary["max_e_norm_total"].get<double>());
}

// Under `wheels` Fig. 6's error does not settle with or without a limit (no wheel makes the
// lateral force, final ‖e‖ 5.17 both); the limit binds in the transient, which it changes:
// the robots keep farther from the boundary (minimum distance 1.62 against 2.16 m).
TEST(RobustPresetsTest, RobustSaturationBindsIsNeverExceededAndMovesTheTrajectory) {
  json free = Preset("robust-saturation");
  free.erase("actuation");
  const RunOutput unlimited = RunPreset(free);
  const RunOutput limited = RunPreset(Preset("robust-saturation"));
  ASSERT_EQ(limited.status, RunStatus::kCompleted);
  const double limit = limited.summary["saturation"]["limit"].get<double>();
  EXPECT_GT(unlimited.summary["max_abs_uce"].get<double>(), limit);  // the limit binds
  EXPECT_LE(limited.max_abs_applied, limit);
  EXPECT_EQ(limited.summary["saturation"]["max_abs_applied"].get<double>(), limit);
  double bound = 0;
  for (const json& f : limited.summary["saturation"]["time_fraction"]) bound += f.get<double>();
  EXPECT_GT(bound, 0.0);
  EXPECT_NEAR(limited.summary["min_boundary_distance"].get<double>(), 1.618, 1e-3);
  EXPECT_NEAR(unlimited.summary["min_boundary_distance"].get<double>(), 2.163, 1e-3);
}

TEST(RobustPresetsTest, Fig6DelaySettlesLaterThanFig6AndFiftyPeriodsNeverSettle) {
  const RunOutput ideal = RunPreset(Preset("paper-fig6"));
  json doc = Preset("paper-fig6-delay");
  const RunOutput delayed = RunPreset(doc);
  ASSERT_EQ(delayed.status, RunStatus::kCompleted);
  EXPECT_GT(BandSettlingTime(delayed), BandSettlingTime(ideal) + 5.0);
  EXPECT_LT(BandSettlingTime(delayed), 60.0);
  doc["sensing"]["delay"] = 50;
  const RunOutput lost = RunPreset(doc);
  EXPECT_EQ(lost.status, RunStatus::kCompleted);  // finite to the end: lost, not blown up
  EXPECT_GT(BandSettlingTime(lost), 469.0);
}

TEST(RobustPresetsTest, SwitchingGraphWarnsOfItsIntervalWithoutASpanningTree) {
  ParseResult parsed = ParseScenario(Preset("switching-graph"));
  ASSERT_TRUE(parsed.scenario.has_value());
  const Diagnostics diagnostics = Diagnose(*parsed.scenario);
  EXPECT_TRUE(std::any_of(diagnostics.warnings.begin(), diagnostics.warnings.end(),
                          [](const std::string& w) {
                            return w.find(
                                       "no spanning tree rooted at the leader for t in "
                                       "[100, 150.01)") != std::string::npos;
                          }));
}

}  // namespace
}  // namespace guk
