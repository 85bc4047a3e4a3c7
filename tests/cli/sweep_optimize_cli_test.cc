// Studies over JSON pointers and optimisation studies as `guk run` meets them: the folders,
// summary.csv with the parameters as written and an optimisation's incumbent, optimize.json,
// and the commands that refuse an optimisation.

#include <filesystem>
#include <fstream>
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

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

class StudyCliTest : public guk::testing::CliFixture {
 protected:
  StudyCliTest() : CliFixture("guk_study_cli_") {}

  void SetUp() override {
    CliFixture::SetUp();
    std::ofstream(dir_ / "small.json") << guk::test_support::ThreeRobotScenario(0.5).dump();
  }
};

TEST_F(StudyCliTest, APointerGridRunsEveryPointWithTheValueWrittenInAndTheColumnAsWritten) {
  Write("grid.json", R"({"kind": "sweep", "scenario": "small.json",
                         "grid": {"/sim/t_end": [0.2, 0.4], "alpha": [2]}})");
  const Result r = Guk("run grid.json --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> csv = Lines(ReadFile(dir_ / "out/summary.csv"));
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_TRUE(csv[0].starts_with("point,alpha,/sim/t_end,run,status,")) << csv[0];
  EXPECT_TRUE(csv[2].starts_with("1,2,0.4,,completed,")) << csv[2];
  // The run of point 1 went to t = 0.4 s: its summary says so.
  const json summary = json::parse(ReadFile(dir_ / "out/1/summary.json"));
  EXPECT_DOUBLE_EQ(summary["t_end"].get<double>(), 0.4);
}

TEST_F(StudyCliTest, AnOptimisationStoresEveryEvaluationWithTheIncumbentAndItsOutcome) {
  Write("opt.json", R"({"kind": "sweep", "scenario": "small.json",
      "optimize": {"parameters": {"alpha": [0.5, 8]}, "objective": "max_abs_uce",
                   "constraints": ["final_e_norm_total <= 1e9"], "budget": 6, "starts": 2,
                   "seed": 3}})");
  const Result r = Guk("run opt.json --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json outcome = json::parse(ReadFile(dir_ / "out/optimize.json"));
  EXPECT_EQ(outcome["algorithm"], "cobyla");
  EXPECT_EQ(outcome["evaluations"], 6);
  EXPECT_EQ(outcome["stop"], "budget");
  ASSERT_TRUE(outcome["best"].is_object());
  const std::vector<std::string> csv = Lines(ReadFile(dir_ / "out/summary.csv"));
  ASSERT_EQ(csv.size(), 7u);
  EXPECT_TRUE(csv[0].starts_with("point,alpha,run,status,start,objective,feasible,incumbent,"))
      << csv[0];
  // Point 0 is start 0 at the middle of the box, and the first incumbent.
  EXPECT_TRUE(csv[1].starts_with("0,4.25,,completed,0,")) << csv[1];
  EXPECT_TRUE(csv[2].starts_with("1,")) << csv[2];
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / std::to_string(k) / "summary.json")) << k;
  }
  // The best point's objective is its run's max_abs_uce.
  const json best =
      json::parse(ReadFile(dir_ / "out" / outcome["best"]["point"].dump() / "summary.json"));
  EXPECT_EQ(best["max_abs_uce"], outcome["best"]["objective"]);
  // The same definition again: the same points.
  const Result again = Guk("run opt.json --out again");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const std::vector<std::string> csv2 = Lines(ReadFile(dir_ / "again/summary.csv"));
  for (std::size_t k = 1; k < 7; ++k) {
    EXPECT_EQ(csv[k].substr(0, csv[k].find(",,")), csv2[k].substr(0, csv2[k].find(",,")));
  }
}

TEST_F(StudyCliTest, AnOptimisationWithoutAFeasiblePointExitsOneAndSaysSo) {
  Write("opt.json", R"({"kind": "sweep", "scenario": "small.json",
      "optimize": {"parameters": {"alpha": [0.5, 8]}, "objective": "max_abs_uce",
                   "constraints": ["steps <= 0"], "budget": 3}})");
  const Result r = Guk("run opt.json --out out");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("3 evaluations, stopped: no_feasible_point"), std::string::npos) << r.out;
  EXPECT_EQ(json::parse(ReadFile(dir_ / "out/optimize.json"))["best"], nullptr);
}

TEST_F(StudyCliTest, BadOptimisationsAndCommandsThatNeedKnownPointsAreRefused) {
  Write("opt.json", R"({"kind": "sweep", "scenario": "small.json",
      "optimize": {"parameters": {"alpha": [0.5, 8]}, "objective": "settling_tim"}})");
  Result r = Guk("run opt.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /optimize/objective: col 1: unknown name 'settling_tim'"),
            std::string::npos)
      << r.err;
  // A pointer no point can take is refused before any run.
  Write("opt.json", R"({"kind": "sweep", "scenario": "small.json",
      "optimize": {"parameters": {"/sim/t_end/x": [0.5, 8]}, "objective": "steps"}})");
  r = Guk("run opt.json --out out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /optimize/parameters/~1sim~1t_end~1x: the scenario's /sim/t_end"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  Write("opt.json", R"({"kind": "sweep", "scenario": "small.json",
      "optimize": {"parameters": {"alpha": [0.5, 8]}, "objective": "steps"}})");
  r = Guk("run opt.json --list");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("points are chosen as it runs"), std::string::npos) << r.err;
  r = Guk("sweep submit opt.json --slurm --spool spool");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /optimize: an optimisation study chooses its points as it runs"),
            std::string::npos)
      << r.err;
}

}  // namespace
