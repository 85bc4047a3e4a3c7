// Sweep definitions as `guk run` meets them (engine/scenario/sweep.h): grids in their stated order,
// Monte Carlo draws that depend only on the seed, --point K, --list, summary.csv, and errors
// that point into the sweep.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_fixture.h"
#include "tests/support/three_robot_scenario.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using Result = guk::testing::CliResult;
using guk::testing::ReadFile;

std::vector<json> JsonLines(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(json::parse(line));
  return out;
}

class SweepCliTest : public guk::testing::CliFixture {
 protected:
  SweepCliTest() : CliFixture("guk_sweep_cli_") {}

  void SetUp() override {
    CliFixture::SetUp();
    std::ofstream(dir_ / "small.json") << guk::test_support::ThreeRobotScenario(0.5).dump();
  }
};

TEST_F(SweepCliTest, AGridIsTheCartesianProductWithTheFirstParameterSlowest) {
  // Written beta first: the canonical order (alpha, beta, …) decides, not the document's.
  Write("grid.json", R"({"kind": "sweep", "scenario": "small.json",
                         "grid": {"beta": [0.5, 1, 2], "alpha": [1, 4]}})");
  const Result r = Guk("run grid.json --list");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<json> points = JsonLines(r.out);
  ASSERT_EQ(points.size(), 6u);
  const double expected[6][2] = {{1, 0.5}, {1, 1}, {1, 2}, {4, 0.5}, {4, 1}, {4, 2}};
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(points[k]["point"], k);
    EXPECT_EQ(points[k]["params"]["alpha"], expected[k][0]) << k;
    EXPECT_EQ(points[k]["params"]["beta"], expected[k][1]) << k;
    // An ordinary scenario: the gains written into it, nothing else of the sweep.
    EXPECT_EQ(points[k]["scenario"]["gains"]["alpha"], expected[k][0]);
    EXPECT_EQ(points[k]["scenario"]["gains"]["beta"], expected[k][1]);
    EXPECT_EQ(points[k]["scenario"]["version"], 1);
  }
  // A listed scenario runs as itself with guk run, like the point does with --point.
  std::ofstream(dir_ / "p4.json") << points[4]["scenario"].dump();
  ASSERT_EQ(Guk("run p4.json --out alone").exit_code, 0);
  ASSERT_EQ(Guk("run grid.json --point 4 --out point4").exit_code, 0);
  EXPECT_EQ(ReadFile(dir_ / "alone/samples.csv"), ReadFile(dir_ / "point4/samples.csv"));
}

TEST_F(SweepCliTest, ARandomStudyDependsOnlyOnItsSeed) {
  const std::string sweep = R"({"kind": "sweep", "scenario": "small.json",
      "random": {"count": 5, "seed": 42, "alpha": {"uniform": [1, 3]},
                 "initial.position": {"normal": [0, 0.5]}, "initial.theta": {"uniform": [-0.1, 0.1]},
                 "initial.speed": {"uniform": [0, 1]}}})";
  Write("mc.json", sweep);
  const Result a = Guk("run mc.json --list");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(Guk("run mc.json --list").out, a.out) << "the same seed draws the same points";
  const std::vector<json> points = JsonLines(a.out);
  ASSERT_EQ(points.size(), 5u);
  // mt19937_64 seeded with 42: its first output is fixed by the standard, and so is the first
  // alpha, 1 + 2·(x >> 11)·2⁻⁵³.
  std::mt19937_64 engine(42);
  const double u = static_cast<double>(engine() >> 11) / 9007199254740992.0;
  EXPECT_EQ(points[0]["params"]["alpha"].get<double>(), 1 + 2 * u);
  for (const json& p : points) {
    const double alpha = p["params"]["alpha"];
    EXPECT_GE(alpha, 1);
    EXPECT_LT(alpha, 3);
    ASSERT_EQ(p["params"]["initial.position"].size(), 2u) << "one [dx, dy] per follower";
    ASSERT_EQ(p["params"]["initial.theta"].size(), 2u);
    // Follower 2 started at (−1, 1, θ = 1): displaced by its draws.
    const json& d = p["params"]["initial.position"][1];
    const json& robot = p["scenario"]["robots"]["initial"][2];
    EXPECT_DOUBLE_EQ(robot["x"].get<double>(), -1 + d[0].get<double>());
    EXPECT_DOUBLE_EQ(robot["y"].get<double>(), 1 + d[1].get<double>());
    const double theta = 1 + p["params"]["initial.theta"][1].get<double>();
    EXPECT_DOUBLE_EQ(robot["theta"].get<double>(), theta);
    const double v = p["params"]["initial.speed"][1];
    EXPECT_DOUBLE_EQ(robot["vx"].get<double>(), v * std::cos(theta)) << "along the new heading";
    EXPECT_EQ(p["scenario"]["robots"]["initial"][0]["x"], 0) << "the leader is not moved";
  }
  EXPECT_NE(points[0]["params"], points[1]["params"]);

  json seven = json::parse(sweep);
  seven["random"]["seed"] = 7;
  Write("mc7.json", seven.dump());
  EXPECT_NE(JsonLines(Guk("run mc7.json --list").out)[0]["params"], points[0]["params"]);
  // --point K alone draws what the whole study drew for K.
  ASSERT_EQ(Guk("run mc.json --point 3 --out p3").exit_code, 0);
  const json s3 = json::parse(ReadFile(dir_ / "p3/summary.json"));
  EXPECT_EQ(s3["status"], "completed");
  std::ofstream(dir_ / "s3.json") << points[3]["scenario"].dump();
  ASSERT_EQ(Guk("run s3.json --out s3").exit_code, 0);
  EXPECT_EQ(ReadFile(dir_ / "p3/samples.csv"), ReadFile(dir_ / "s3/samples.csv"));
}

TEST_F(SweepCliTest, ErrorsPointIntoTheSweep) {
  Write("g.json", R"({"kind": "sweep", "scenario": "small.json",
                      "grid": {"alpha": [1, 2, -3], "beta": [1]}})");
  Result r = Guk("run g.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /grid/alpha/2: must be > 0, got -3"), std::string::npos) << r.err;

  Write("r.json", R"({"kind": "sweep", "scenario": "small.json",
                      "random": {"count": 20, "seed": 1, "beta": {"normal": [0, 1]}}})");
  r = Guk("run r.json --list");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /random/beta: point "), std::string::npos) << r.err;

  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {R"("grid": {"kappa": [1]})", "error: /grid/kappa: unknown parameter 'kappa'"},
           {R"("grid": {"alpha": []})", "error: /grid/alpha: must be a non-empty list"},
           {R"("grid": {"alpha": [1, "x"]})", "error: /grid/alpha/1: must be a number"},
           {R"("random": {"seed": 1, "alpha": {"uniform": [1, 2]}})",
            "error: /random/count: is required"},
           {R"("random": {"count": 3, "seed": 1, "alpha": {"uniform": [2, 1]}})",
            "error: /random/alpha/uniform: must be [a, b] with a <= b"},
           {R"("random": {"count": 3, "seed": 1, "alpha": {"poisson": [2, 1]}})",
            "error: /random/alpha/poisson: unknown distribution 'poisson'"},
           {R"("grid": {"alpha": [1]}, "random": {"count": 1, "seed": 1})",
            "give one of \"points\", \"grid\", \"random\" and \"optimize\""},
           {R"("points": [{"initial.theta": [1, 2, 3]}])",
            "error: /points/0/initial.theta: must be a number (for every follower) or a list of 2"},
       }) {
    Write("bad.json", R"({"kind": "sweep", "scenario": "small.json", )" + text + "}");
    r = Guk("run bad.json --list");
    EXPECT_EQ(r.exit_code, 2) << text;
    EXPECT_NE(r.err.find(expected), std::string::npos) << text << "\n" << r.err;
  }
  Write("big.json", R"({"kind": "sweep", "scenario": "small.json",
      "grid": {"alpha": [1,2,3,4,5,6,7,8,9,10], "beta": [1,2,3,4,5,6,7,8,9,10],
               "gamma1": [1,2,3,4,5,6,7,8,9,10], "gamma2": [1,2,3,4,5,6,7,8,9,10],
               "initial.theta": [1,2,3,4,5,6,7,8,9,10], "initial.speed": [1,2,3,4,5,6,7,8,9,10]}})");
  r = Guk("run big.json --list");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /grid: expands to more than 100000 points"), std::string::npos)
      << r.err;
  r = Guk("run g.json --point 9");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--point 9 is not in the sweep: it has 3 points"), std::string::npos);
  EXPECT_EQ(Guk("run small.json --point 0").exit_code, 2) << "--point is for sweeps";
}

TEST_F(SweepCliTest, OutWritesTheSummaryTable) {
  Write("g.json", R"({"kind": "sweep", "scenario": "small.json",
                      "grid": {"alpha": [1, 2], "gamma1": [3]}})");
  const Result r = Guk("run g.json --out s");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = ReadFile(dir_ / "s/summary.csv");
  std::istringstream in(csv);
  std::string header, row0, row1, extra;
  std::getline(in, header);
  std::getline(in, row0);
  std::getline(in, row1);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header,
            "point,alpha,gamma1,run,status,final_e_norm_total,max_e_norm_total,settling_time,"
            "min_boundary_distance,breach_t,breach_robot,region_active_frames,max_abs_uce,"
            "max_abs_uci,steps,wall_s");
  EXPECT_TRUE(row0.starts_with("0,1,3,,completed,")) << row0;
  EXPECT_TRUE(row1.starts_with("1,2,3,,completed,")) << row1;
  // The figures are the point's summary.json.
  const json s1 = json::parse(ReadFile(dir_ / "s/1/summary.json"));
  std::string figure = row1.substr(std::string("1,2,3,,completed,").size());
  figure = figure.substr(0, figure.find(','));
  EXPECT_EQ(std::stod(figure), s1["final_e_norm_total"].get<double>());
  EXPECT_GT(s1["max_abs_uce"].get<double>(), 0) << "peak |Uce| is in every summary";
}

}  // namespace
