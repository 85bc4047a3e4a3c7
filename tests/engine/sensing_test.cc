// engine/sensing.*: the controller evaluated from held, noisy and delayed measurements (the
// scenario's `sensing`).

#include "engine/sensing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/constraint_stack.h"
#include "engine/diagnostics.h"
#include "engine/model.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/samples_csv.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/summary.h"
#include "engine/simulation.h"
#include "engine/workspace.h"
#include "tests/engine/parse_or_fail.h"

namespace guk {
namespace {

using nlohmann::json;

// Four robots converging to a fixed formation behind a leader on a straight path.
json BaseScenario() {
  return json::parse(R"json({
    "version": 1, "name": "sensing",
    "robots": {"params": {"m": 1.2, "J": 0.8, "d": 0.05, "l": 0.1},
               "initial": [{"x": 0, "y": 0, "theta": 0.3, "vx": 0.2},
                           {"x": -1, "y": 1, "theta": 0.1},
                           {"x": -2, "y": -1, "theta": -0.4},
                           {"x": -3, "y": 0.5, "theta": 0.6}]},
    "topology": {"edges": [{"from": 1, "to": 2, "weight": 1}, {"from": 2, "to": 3, "weight": 0.5},
                           {"from": 1, "to": 3, "weight": 0.4}],
                 "leader": [{"to": 1, "weight": 2}]},
    "leader": {"q": ["0.2*t", "0", "0"]},
    "formation": {"h": [["-1.5", "0.5", "0"], ["-3", "0", "0"], ["-4.5", "-0.5", "0"]]},
    "gains": {"alpha": 2, "beta": 1.5},
    "sim": {"t_end": 40, "dt_out": 0.1}
  })json");
}

json WithSensing(json doc, double position, double heading, double velocity, long seed,
                 long delay) {
  doc["sensing"] = {
      {"noise",
       {{"position", position}, {"heading", heading}, {"velocity", velocity}, {"seed", seed}}},
      {"delay", delay}};
  return doc;
}

struct RunOutput {
  std::string csv;
  std::vector<double> t, e_norm_total;
  json summary;
  RunStatus status = RunStatus::kRunning;
};

RunOutput RunScenario(const json& doc) {
  const Scenario scenario = testing::ParseOrFail(doc);
  Simulation simulation(scenario);
  RunOutput out;
  const auto record = [&] {
    AppendFrameRows(simulation.frame(), out.csv, false);
    out.t.push_back(simulation.frame().t);
    out.e_norm_total.push_back(simulation.frame().e_norm_total);
  };
  record();
  while (simulation.Advance()) record();
  out.status = simulation.status();
  out.summary = SummaryJson(simulation, Diagnostics{});
  return out;
}

// √(mean ‖e‖²) over the frames of the run's last half.
double LastHalfRms(const RunOutput& run) {
  const double t_half = 0.5 * run.t.back();
  double sum = 0;
  long count = 0;
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    if (run.t[k] < t_half) continue;
    sum += run.e_norm_total[k] * run.e_norm_total[k];
    ++count;
  }
  return std::sqrt(sum / static_cast<double>(count));
}

bool HasError(const json& doc, const std::string& path, const std::string& part) {
  const std::vector<ValidationError> errors = ParseScenario(doc).errors;
  for (const ValidationError& e : errors) {
    if (e.path == path && e.message.find(part) != std::string::npos) return true;
  }
  ADD_FAILURE() << "no error at " << path << " containing '" << part << "'; got:";
  for (const ValidationError& e : errors) ADD_FAILURE() << e.path << ": " << e.message;
  return false;
}

TEST(SensingTest, ZeroNoiseAndNoDelayGiveTheBytesOfTheScenarioWithoutTheKey) {
  const json base = BaseScenario();
  const std::string expected = RunScenario(base).csv;
  EXPECT_EQ(RunScenario(WithSensing(base, 0, 0, 0, 3, 0)).csv, expected);
  EXPECT_EQ(BuildSensing(testing::ParseOrFail(WithSensing(base, 0, 0, 0, 3, 0))), nullptr);
  // A key that is not neutral moves the samples (the comparison above can fail).
  EXPECT_NE(RunScenario(WithSensing(base, 0, 0, 0, 3, 1)).csv, expected);
  EXPECT_NE(RunScenario(WithSensing(base, 0.01, 0, 0, 3, 0)).csv, expected);
}

TEST(SensingTest, NoiseIsDrawnControlInstantThenRobotThenComponentAndTheDelayedRowIsHeld) {
  const Model model =
      BuildModel(testing::ParseOrFail(WithSensing(BaseScenario(), 0.5, 0.05, 0.2, 11, 2)));
  Workspace ws(model);
  // The stream and transform written out: mt19937_64(11), two outputs per draw.
  std::mt19937_64 engine(11);
  const double sigma[6] = {0.5, 0.5, 0.05, 0.2, 0.2, 0.2};
  const int dof = model.dof;
  std::vector<std::vector<double>> measured;
  for (int instant = 0; instant < 5; ++instant) {
    std::vector<double> x(static_cast<std::size_t>(2 * dof));
    for (int k = 0; k < 2 * dof; ++k) x[static_cast<std::size_t>(k)] = 10.0 * instant + 0.1 * k;
    ASSERT_TRUE(SampleSensing(model, ws.sensing, x.data()));
    std::vector<double> y = x;
    for (int i = 0; i < model.nodes; ++i) {
      for (int c = 0; c < 6; ++c) {
        const double u1 = static_cast<double>((engine() >> 11) + 1) / 9007199254740992.0;
        const double u2 = static_cast<double>(engine() >> 11) / 9007199254740992.0;
        const double expected =
            sigma[c] * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
        const int at = c < 3 ? 3 * i + c : dof + 3 * i + c - 3;
        EXPECT_EQ(ws.sensing.noise[static_cast<std::size_t>(at)], expected) << instant << i << c;
        y[static_cast<std::size_t>(at)] += expected;
      }
    }
    measured.push_back(y);
    // y(t_{k−2}), y(t_0) while k < 2.
    EXPECT_EQ(ws.sensing.neighbours, measured[static_cast<std::size_t>(std::max(0, instant - 2))])
        << instant;
  }
}

TEST(SensingTest, DelayedFormationCorrectionIsEquation30OnEachRobotsOwnView) {
  // Independent route: for each robot i, the undelayed (30) on the state whose row i is robot
  // i's own and every other row the neighbours' measurement, and robot i's row of it.
  const Scenario scenario = testing::ParseOrFail(WithSensing(BaseScenario(), 0.3, 0.1, 0.3, 5, 3));
  const Model model = BuildModel(scenario);
  Scenario exact_scenario = scenario;
  exact_scenario.sensing.reset();
  const Model exact = BuildModel(exact_scenario);
  const Controls controls = InitialControls(scenario);
  Workspace ws(model);
  const int dof = model.dof;
  std::vector<double> x(static_cast<std::size_t>(2 * dof));
  for (int instant = 0; instant < 4; ++instant) {
    for (int k = 0; k < 2 * dof; ++k) {
      x[static_cast<std::size_t>(k)] = std::sin(1.3 * k + instant);
    }
    SampleSensing(model, ws.sensing, x.data());
  }
  const double t = 1.7;
  CalcAcceleration(model, controls, false, t, x.data(), x.data() + dof, ws);
  for (int i = 0; i < model.nodes; ++i) {
    std::vector<double> view = ws.sensing.neighbours;
    for (int k = 0; k < 3; ++k) {
      const auto q = static_cast<std::size_t>(3 * i + k);
      const auto v = static_cast<std::size_t>(dof + 3 * i + k);
      view[q] = x[q] + ws.sensing.noise[q];
      view[v] = x[v] + ws.sensing.noise[v];
    }
    Workspace exact_ws(exact);
    EvalReferences(exact, t, exact_ws);
    CalcFormationCorrection(exact, controls, view.data(), view.data() + dof, exact_ws);
    for (int k = 0; k < 3; ++k) {
      const auto at = static_cast<std::size_t>(3 * i + k);
      EXPECT_NEAR(ws.accel_formation[at], exact_ws.accel_formation[at], 1e-12) << i << " " << k;
    }
  }
}

TEST(SensingTest, TheSameSeedGivesTheSameBytesAndAnotherSeedDiffers) {
  const json noisy = WithSensing(BaseScenario(), 0.01, 0.002, 0.01, 3, 2);
  const std::string first = RunScenario(noisy).csv;
  EXPECT_EQ(RunScenario(noisy).csv, first);
  EXPECT_NE(RunScenario(WithSensing(BaseScenario(), 0.01, 0.002, 0.01, 4, 2)).csv, first);
}

TEST(SensingTest, SteadyStateErrorGrowsLinearlyWithTheNoiseSigma) {
  // Without noise ‖e‖ decays to 0; with noise it settles to a floor proportional to σ (the
  // closed loop is linear in the noise once the error is small): doubling σ doubles the RMS of
  // ‖e‖ over the last half, within the 1.6–2.4 band of a finite sample.
  const double sigma = 0.005;
  const double rms1 =
      LastHalfRms(RunScenario(WithSensing(BaseScenario(), sigma, sigma, sigma, 7, 0)));
  const double rms2 =
      LastHalfRms(RunScenario(WithSensing(BaseScenario(), 2 * sigma, 2 * sigma, 2 * sigma, 7, 0)));
  const double rms0 = LastHalfRms(RunScenario(BaseScenario()));
  EXPECT_LT(rms0, 0.05 * rms1) << rms0 << " " << rms1;
  RecordProperty("rms_ratio", std::to_string(rms2 / rms1));
  EXPECT_GE(rms2 / rms1, 1.6) << rms1 << " " << rms2;
  EXPECT_LE(rms2 / rms1, 2.4) << rms1 << " " << rms2;
}

TEST(SensingTest, ValidationNamesTheKeyOfABadSigmaOrDelay) {
  const json base = BaseScenario();
  EXPECT_TRUE(HasError(WithSensing(base, -0.1, 0, 0, 3, 0), "/sensing/noise/position",
                       "must be ≥ 0 (a standard deviation), got -0.1"));
  EXPECT_TRUE(HasError(WithSensing(base, 0, -1, 0, 3, 0), "/sensing/noise/heading", "must be ≥ 0"));
  EXPECT_TRUE(HasError(WithSensing(base, 0, 0, 0, 3, -1), "/sensing/delay",
                       "must be an integer ≥ 0 (control periods), got -1"));
  json fractional = base;
  fractional["sensing"] = {{"delay", 1.5}};
  EXPECT_TRUE(HasError(fractional, "/sensing/delay", "must be an integer ≥ 0"));
  json text = base;
  text["sensing"] = {{"delay", "2"}};
  EXPECT_TRUE(HasError(text, "/sensing/delay", "must be an integer ≥ 0"));
  json no_seed = base;
  no_seed["sensing"] = {{"noise", {{"position", 0.1}}}};
  EXPECT_TRUE(HasError(no_seed, "/sensing/noise/seed", ""));
  json unknown = base;
  unknown["sensing"] = {{"lag", 2}};
  EXPECT_TRUE(HasError(unknown, "/sensing/lag", "unknown key"));
}

TEST(SensingTest, TheScenarioJsonCarriesTheSensingKey) {
  const Scenario scenario =
      testing::ParseOrFail(WithSensing(BaseScenario(), 0.01, 0.002, 0.03, 9, 4));
  const Scenario back = testing::ParseOrFail(ScenarioToJson(scenario));
  ASSERT_TRUE(back.sensing.has_value());
  EXPECT_EQ(*back.sensing, *scenario.sensing);
  EXPECT_EQ(back.sensing->delay, 4);
  EXPECT_EQ(back.sensing->seed, 9u);
}

TEST(SensingTest, DiagnosticsSayTheorem1DoesNotHoldUnderDelayOrNoise) {
  const auto warns = [](const json& doc, const std::string& part) {
    const Diagnostics diagnostics = Diagnose(testing::ParseOrFail(doc));
    for (const std::string& w : diagnostics.warnings) {
      if (w.find(part) != std::string::npos && w.find("Theorem 1") != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(warns(WithSensing(BaseScenario(), 0, 0, 0, 3, 2), "sensing.delay"));
  EXPECT_FALSE(warns(WithSensing(BaseScenario(), 0, 0, 0, 3, 2), "sensing.noise"));
  EXPECT_TRUE(warns(WithSensing(BaseScenario(), 0.01, 0, 0, 3, 0), "sensing.noise"));
  EXPECT_FALSE(warns(WithSensing(BaseScenario(), 0, 0, 0, 3, 0), "sensing"));
}

// The last frame time with ‖e‖ at or above 5 % of the run's peak: the settling time to a band,
// which stays defined when a delay leaves a floor above the engine's 1e-3 of the peak.
double BandSettlingTime(const RunOutput& run, double* peak_out) {
  double peak = 0;
  for (const double e : run.e_norm_total) peak = std::max(peak, e);
  double last = run.t.front();
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    if (run.e_norm_total[k] >= 0.05 * peak) last = run.t[k];
  }
  *peak_out = peak;
  return last;
}

TEST(SensingTest, AGrowingDelayDelaysFig6sSettlingUntilTheFormationIsLost) {
  // paper-fig6 (control_dt 0.01 s): the 5 % settling time of ‖e‖ grows with d; from d = 50
  // (0.5 s) ‖e‖ never returns below 5 % of its peak within the 470 s; at d = 300 (3 s) the
  // error grows past the peak of the initial transient (22.5 against 20.2): the formation
  // diverges from its desired shape instead of converging to it.
  // Measured: d = 0, 5, 10, 20, 30 settle at 23.9, 24.9, 25.6, 26.5, 36.0 s.
  const auto run = [](long d, double* peak) {
    json doc = *FindPreset("paper-fig6");
    doc["sensing"] = {{"delay", d}};
    const RunOutput out = RunScenario(doc);
    EXPECT_EQ(out.status, RunStatus::kCompleted) << d;
    return BandSettlingTime(out, peak);
  };
  double peak0 = 0, peak = 0;
  double previous = run(0, &peak0);
  EXPECT_NEAR(previous, 23.9, 0.05);
  for (const long d : {5L, 10L, 20L, 30L}) {
    const double settling = run(d, &peak);
    EXPECT_GT(settling, previous) << d;
    EXPECT_LT(settling, 40.0) << d;
    previous = settling;
  }
  EXPECT_GT(run(50, &peak), 469.0);
  run(300, &peak);
  EXPECT_GT(peak, 1.1 * peak0) << peak << " vs " << peak0;
}

}  // namespace
}  // namespace guk
