// engine/plant.*: robots that differ from the controller's model (a plant of other
// parameters, a disturbance force, a torque limit on the wheels). The dense agreement with an
// independent computation is tests/reference (plant-disturbance.json, plant-saturation.json).

#include "engine/plant.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/model.h"
#include "engine/robot.h"
#include "engine/scenario/samples_csv.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/summary.h"
#include "engine/simulation.h"
#include "tests/engine/parse_or_fail.h"

namespace guk {
namespace {

using nlohmann::json;

// Four robots, the leader on a path, a formation that turns: torques of a few hundredths.
json BaseScenario(const std::string& actuation) {
  json doc = json::parse(R"json({
    "version": 1, "name": "plant",
    "robots": {"params": {"m": 1.2, "J": 0.8, "d": 0.05, "l": 0.1},
               "initial": [{"x": 0, "y": 0, "theta": 0.3, "vx": 0.2},
                           {"x": -1, "y": 1, "theta": 0.1, "m": 2},
                           {"x": -2, "y": -1, "theta": -0.4, "J": 1.5},
                           {"x": -3, "y": 0.5, "theta": 0.6, "d": 0.08, "l": 0.15}]},
    "topology": {"edges": [{"from": 1, "to": 2, "weight": 1}, {"from": 2, "to": 3, "weight": 0.5},
                           {"from": 1, "to": 3, "weight": 0.4}],
                 "leader": [{"to": 1, "weight": 2}]},
    "leader": {"q": ["0.2*t", "0.5*sin(0.2*t)", "0"]},
    "formation": {"params": {"s": 1.5},
                  "h": [["-s", "0.3*sin(t)", "0"], ["-2*s", "0", "0.1*t^2/(1 + t^2)"],
                        ["-3*s", "-0.3*sin(t)", "0"]]},
    "gains": {"alpha": 2, "beta": 1.5},
    "sim": {"t_end": 8, "dt_out": 0.1}
  })json");
  doc["sim"]["actuation"] = actuation;
  return doc;
}

struct RunOutput {
  std::string csv;
  json summary;
  std::vector<Frame> frames;
};

RunOutput RunScenario(const json& doc) {
  const Scenario scenario = testing::ParseOrFail(doc);
  Simulation simulation(scenario);
  RunOutput out;
  const bool limit = scenario.actuation.torque_limit.has_value();
  AppendFrameRows(simulation.frame(), out.csv, limit);
  out.frames.push_back(simulation.frame());
  while (simulation.Advance()) {
    AppendFrameRows(simulation.frame(), out.csv, limit);
    out.frames.push_back(simulation.frame());
  }
  EXPECT_EQ(simulation.status(), RunStatus::kCompleted) << simulation.failure();
  out.summary = SummaryJson(simulation, Diagnostics{});
  return out;
}

// The CSV rows without the torque-limit columns at their ends.
std::string SharedColumns(const std::string& csv) {
  std::string out;
  std::size_t start = 0;
  while (start < csv.size()) {
    const std::size_t end = csv.find('\n', start);
    std::string row = csv.substr(start, end - start);
    for (int k = 0; k < 2; ++k) row.erase(row.rfind(','));
    out += row + "\n";
    start = end + 1;
  }
  return out;
}

std::vector<ValidationError> Errors(const json& doc) { return ParseScenario(doc).errors; }

bool HasError(const json& doc, const std::string& path, const std::string& part) {
  for (const ValidationError& e : Errors(doc)) {
    if (e.path == path && e.message.find(part) != std::string::npos) return true;
  }
  ADD_FAILURE() << "no error at " << path << " containing '" << part << "'; got:";
  for (const ValidationError& e : Errors(doc)) ADD_FAILURE() << e.path << ": " << e.message;
  return false;
}

TEST(PlantTest, PlantAccelerationInvertsTheMassMatrixOfEquation1) {
  const RobotParams params{1.3, 0.7, 0.06, 0.12};
  for (const double theta : {0.0, 0.4, -2.1, 3.0}) {
    const Vec3 force = {0.3, -0.2, 0.05};
    const Vec3 accel = PlantAcceleration(params, Heading::Of(theta), force);
    const Eigen::Vector3d back =
        MassMatrix(params, theta) * Eigen::Vector3d(accel[0], accel[1], accel[2]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], force[k], 1e-15) << theta;
  }
}

TEST(PlantTest, PlantParamsTakeTheModelThenPlantParamsThenTheRobotsEntry) {
  json doc = BaseScenario("ideal");
  doc["plant"] = {{"params", {{"m", 1.5}}}, {"robots", {{{"robot", 2}, {"J", 2.5}}}}};
  const Scenario s = testing::ParseOrFail(doc);
  EXPECT_EQ(PlantParamsOf(s, 0), (RobotParams{1.5, 0.8, 0.05, 0.1}));
  EXPECT_EQ(PlantParamsOf(s, 1), (RobotParams{1.5, 0.8, 0.05, 0.1}));  // its model m = 2 too
  EXPECT_EQ(PlantParamsOf(s, 2), (RobotParams{1.5, 2.5, 0.05, 0.1}));
  EXPECT_EQ(PlantParamsOf(s, 3), (RobotParams{1.5, 0.8, 0.08, 0.15}));
}

TEST(PlantTest, NeutralKeysGiveTheSamplesOfTheScenarioWithoutThem) {
  for (const std::string actuation : {"ideal", "wheels"}) {
    const json base = BaseScenario(actuation);
    const std::string expected = RunScenario(base).csv;
    json neutral = base;
    // The plant spelled out as the model's own values (robot 1's model m is 2, robot 2's J 1.5).
    neutral["plant"] = {{"params", {{"m", 1.2}, {"J", 0.8}}},
                        {"robots", {{{"robot", 1}, {"m", 2}}, {{"robot", 2}, {"J", 1.5}}}}};
    neutral["disturbance"] = {{"force", {"0", "0*sin(t + i)", "t < 0 ? 1 : 0"}}};
    EXPECT_EQ(RunScenario(neutral).csv, expected) << actuation;
    if (actuation == "wheels") {
      neutral["actuation"] = {{"torque_limit", 1e6}};
      const RunOutput limited = RunScenario(neutral);
      EXPECT_EQ(SharedColumns(limited.csv), expected);
      EXPECT_EQ(limited.summary["saturation"]["time_fraction"], json::array({0, 0, 0, 0}));
    }
  }
}

TEST(PlantTest, AMassMismatchOrADisturbanceMovesTheTrajectory) {
  const json base = BaseScenario("ideal");
  const std::string expected = RunScenario(base).csv;
  json heavier = base;
  heavier["plant"] = {{"params", {{"m", 1.44}}}};
  EXPECT_NE(RunScenario(heavier).csv, expected);
  json pushed = base;
  pushed["disturbance"] = {{"force", {"0.01*sin(t + i)", "0", "0"}}};
  EXPECT_NE(RunScenario(pushed).csv, expected);
}

TEST(PlantTest, ABindingTorqueLimitIsNeverExceededAndTheSummarySaysForHowLong) {
  json doc = BaseScenario("wheels");
  const RunOutput free = RunScenario(doc);
  const double peak = free.summary["max_abs_uce"].get<double>();
  const double limit = 0.5 * peak;
  doc["actuation"] = {{"torque_limit", limit}};
  const RunOutput limited = RunScenario(doc);
  EXPECT_NE(SharedColumns(limited.csv), free.csv);
  long saturated_frames = 0;
  for (const Frame& frame : limited.frames) {
    for (const RobotSample& r : frame.robots) {
      EXPECT_LE(std::abs(r.ua_r), limit);
      EXPECT_LE(std::abs(r.ua_l), limit);
      // A commanded torque (Uᶜᵉ + Uᶜⁱ) above the limit is applied at the limit, one within it
      // as commanded.
      const double commanded_r = r.uce_r + r.uci_r;
      const double commanded_l = r.uce_l + r.uci_l;
      EXPECT_NEAR(r.ua_r, std::clamp(commanded_r, -limit, limit), 1e-12);
      EXPECT_NEAR(r.ua_l, std::clamp(commanded_l, -limit, limit), 1e-12);
      saturated_frames += r.saturated;
    }
  }
  EXPECT_GT(saturated_frames, 0);
  const json& saturation = limited.summary["saturation"];
  EXPECT_EQ(saturation["limit"], limit);
  EXPECT_LE(saturation["max_abs_applied"].get<double>(), limit);
  EXPECT_EQ(saturation["max_abs_applied"].get<double>(), limit);
  double fraction_sum = 0;
  for (const json& f : saturation["time_fraction"]) fraction_sum += f.get<double>();
  EXPECT_NEAR(fraction_sum * static_cast<double>(limited.frames.size()),
              static_cast<double>(saturated_frames), 1e-9);
}

TEST(PlantTest, TheKeysRoundTripThroughTheExplicitForm) {
  json doc = BaseScenario("wheels");
  doc["plant"] = {{"params", {{"m", 1.5}, {"l", 0.2}}}, {"robots", {{{"robot", 3}, {"d", 0.1}}}}};
  doc["disturbance"] = {{"force", {"0.1*sin(t + i)", "0", "0.01"}}};
  doc["actuation"] = {{"torque_limit", 0.3}};
  const Scenario s = testing::ParseOrFail(doc);
  EXPECT_EQ(testing::ParseOrFail(ScenarioToJson(s)), s);
}

TEST(PlantTest, InvalidKeysAreErrorsAtTheirPointers) {
  json doc = BaseScenario("ideal");
  doc["plant"] = {{"params", {{"m", 0}}}, {"robots", {{{"robot", 9}, {"J", -1}}}}};
  EXPECT_TRUE(HasError(doc, "/plant/params/m", "must be > 0, got 0"));
  EXPECT_TRUE(HasError(doc, "/plant/robots/0/J", "must be > 0, got -1"));
  EXPECT_TRUE(HasError(doc, "/plant/robots/0/robot", "must be a robot id 0..3"));
  doc["plant"] = {{"robots", {{{"robot", 1}}, {{"robot", 1}}}}};
  EXPECT_TRUE(HasError(doc, "/plant/robots/1/robot", "listed twice"));
  doc["plant"] = {{"params", {{"mass", 1}}}};
  EXPECT_TRUE(HasError(doc, "/plant/params/mass", "unknown key"));

  doc = BaseScenario("ideal");
  doc["actuation"] = {{"torque_limit", 1}};
  EXPECT_TRUE(HasError(doc, "/actuation/torque_limit", "needs sim.actuation \"wheels\""));
  doc = BaseScenario("wheels");
  doc["actuation"] = {{"torque_limit", -1}};
  EXPECT_TRUE(HasError(doc, "/actuation/torque_limit", "must be > 0, got -1"));

  doc = BaseScenario("ideal");
  doc["disturbance"] = {{"force", {"sin(t", "0", "0"}}};
  EXPECT_TRUE(HasError(doc, "/disturbance/force/0", "col"));
  doc["disturbance"] = {{"force", {"0", "q", "0"}}};
  EXPECT_TRUE(HasError(doc, "/disturbance/force/1", "unknown name 'q'"));
  doc["disturbance"] = {{"force", {"0", "0"}}};
  EXPECT_TRUE(HasError(doc, "/disturbance/force", "must be an array of 3 expressions"));
  doc["disturbance"] = {{"force", {"s*i", "0", "0"}}};  // params and i are visible
  EXPECT_TRUE(Errors(doc).empty());
  doc["formation"]["params"]["i"] = 2;
  EXPECT_TRUE(HasError(doc, "/formation/params/i", "'i' is the node index"));
}

// ‖e‖ over the last half of the frames, as a root mean square.
double LateErrorRms(const std::vector<Frame>& frames) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t k = frames.size() / 2; k < frames.size(); ++k) {
    sum += frames[k].e_norm_total * frames[k].e_norm_total;
    ++count;
  }
  return std::sqrt(sum / static_cast<double>(count));
}

json NoisyScenario(double sigma, int seed) {
  json doc = BaseScenario("ideal");
  doc["sim"]["t_end"] = 20;
  doc["disturbance"] = {{"noise", {{"sigma", {sigma, sigma, 0.1 * sigma}}, {"seed", seed}}}};
  return doc;
}

TEST(PlantTest, DisturbanceNoiseIsDrawnControlInstantThenRobotThenComponentByBoxMuller) {
  const Scenario s = testing::ParseOrFail(NoisyScenario(0.5, 7));
  const Model model = BuildModel(s);
  PlantWorkspace pw(model);
  // The stream and transform written out: mt19937_64(7), two outputs per draw,
  // σ·√(−2 ln u₁)·cos(2π u₂) with u₁ ∈ (0, 1], u₂ ∈ [0, 1).
  std::mt19937_64 engine(7);
  const double sigma[3] = {0.5, 0.5, 0.05};
  for (int instant = 0; instant < 3; ++instant) {
    ASSERT_TRUE(DrawHeldNoise(model, pw));
    for (int i = 0; i < model.nodes; ++i) {
      for (int k = 0; k < 3; ++k) {
        const double u1 = static_cast<double>((engine() >> 11) + 1) / 9007199254740992.0;
        const double u2 = static_cast<double>(engine() >> 11) / 9007199254740992.0;
        const double expected =
            sigma[k] * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
        EXPECT_EQ(pw.disturbance_noise[static_cast<std::size_t>(3 * i + k)], expected)
            << instant << " " << i << " " << k;
      }
    }
  }
}

TEST(PlantTest, TheSameSeedGivesTheSameBytesAndAnotherSeedOthers) {
  const std::string first = RunScenario(NoisyScenario(0.02, 3)).csv;
  EXPECT_EQ(RunScenario(NoisyScenario(0.02, 3)).csv, first);
  EXPECT_NE(RunScenario(NoisyScenario(0.02, 4)).csv, first);
  // σ = 0 is no noise: the bytes of the scenario without it.
  json quiet = NoisyScenario(0.0, 3);
  const std::string with_zero_sigma = RunScenario(quiet).csv;
  quiet.erase("disturbance");
  EXPECT_EQ(with_zero_sigma, RunScenario(quiet).csv);
}

TEST(PlantTest, TwiceTheDisturbanceNoiseGivesAboutTwiceTheLateFormationError) {
  // Small noise keeps the closed loop in its linear regime, where the error scales with σ.
  const double rms = LateErrorRms(RunScenario(NoisyScenario(0.002, 11)).frames);
  const double rms2 = LateErrorRms(RunScenario(NoisyScenario(0.004, 11)).frames);
  EXPECT_GT(rms, 0.0);
  EXPECT_GE(rms2 / rms, 1.6);
  EXPECT_LE(rms2 / rms, 2.4);
}

TEST(PlantTest, NoiseErrorsAreAtTheirPointers) {
  json doc = BaseScenario("ideal");
  doc["disturbance"] = {{"noise", {{"sigma", {0.1, -0.2, 0}}, {"seed", 1}}}};
  EXPECT_TRUE(HasError(doc, "/disturbance/noise/sigma/1", "must be ≥ 0"));
  doc["disturbance"] = {{"noise", {{"sigma", {0.1, 0.2}}, {"seed", -1}}}};
  EXPECT_TRUE(HasError(doc, "/disturbance/noise/sigma", "must be an array of 3"));
  EXPECT_TRUE(HasError(doc, "/disturbance/noise/seed", "must be an integer ≥ 0, got -1"));
  doc["disturbance"] = {{"noise", {{"sigma", {0.1, 0.2, 0}}}}};
  EXPECT_TRUE(HasError(doc, "/disturbance/noise/seed", "is required"));
}

bool Warns(const json& doc, const std::string& part) {
  for (const std::string& w : Diagnose(testing::ParseOrFail(doc)).warnings) {
    if (w.find(part) != std::string::npos) return true;
  }
  return false;
}

TEST(PlantTest, TheDiagnosticsSayWhichGuaranteesNoLongerApply) {
  json doc = BaseScenario("wheels");
  EXPECT_FALSE(Warns(doc, "Theorem"));
  doc["plant"] = {{"robots", {{{"robot", 1}, {"m", 2}}}}};  // robot 1's own mass: neutral
  EXPECT_FALSE(Warns(doc, "Theorem 1 assumes the exact model"));
  doc["plant"] = {{"params", {{"m", 1.44}}}};
  EXPECT_TRUE(Warns(doc, "Theorem 1 assumes the exact model"));
  doc["disturbance"] = {{"force", {"0.1*sin(t)", "0", "0"}}};
  EXPECT_TRUE(Warns(doc, "Theorem 1's e → 0 assumes no force"));
  doc["actuation"] = {{"torque_limit", 0.1}};
  EXPECT_TRUE(Warns(doc, "Theorems 1 and 2 assume the force they ask for is applied"));
}

}  // namespace
}  // namespace guk
