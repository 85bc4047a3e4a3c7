// `guk run` and `guk validate` as a script meets them: the real binary, its files, its exit
// codes and its stderr (DESIGN §5).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_fixture.h"
#include "tests/support/small_scenario.h"

namespace {

namespace fs = std::filesystem;

using Result = guk::testing::CliResult;
using guk::testing::ReadFile;

class CliTest : public guk::testing::CliFixture {
 protected:
  CliTest() : CliFixture("guk_cli_") {}

  // Runs small.json into full/, where `name` is a symlink to /dev/full: every write to it fails
  // with ENOSPC, as on a full disk. With `after_a_good_run`, a run that succeeds comes first.
  Result RunWithDevFullAt(const std::string& name, bool after_a_good_run = false);
};

// The shared two-robot scenario with the first follower's x offset h0, top-level keys of
// extra added and t_end as given.
std::string SmallScenario(const std::string& h0 = "2*cos(t)",
                          const nlohmann::json& extra = nlohmann::json::object(),
                          double t_end = 2) {
  nlohmann::json doc = guk::test_support::SmallScenarioDocument();
  doc["formation"]["h"][0][0] = h0;
  doc["sim"]["t_end"] = t_end;
  doc.update(extra);
  return doc.dump(2);
}

Result CliTest::RunWithDevFullAt(const std::string& name, bool after_a_good_run) {
  Write("small.json", SmallScenario());
  fs::create_directories(dir_ / "full");
  if (after_a_good_run) {
    EXPECT_EQ(Guk("run small.json --out full").exit_code, 0);
    EXPECT_TRUE(fs::exists(dir_ / "full" / "summary.json"));
    fs::remove(dir_ / "full" / name);
  }
  fs::create_symlink("/dev/full", dir_ / "full" / name);
  return Guk("run small.json --out full");
}

TEST_F(CliTest, ValidatePrintsDiagnosticsOfAPreset) {
  const Result r = Guk("validate paper-fig3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json d = nlohmann::json::parse(r.out);
  EXPECT_TRUE(d["valid"]);
  EXPECT_TRUE(d["spanning_tree"]);
  EXPECT_EQ(d["eigenvalues"].size(), 5u);
  EXPECT_EQ(d["rank_A"], 12);
  EXPECT_EQ(d["null_space_dim"], 3);
  EXPECT_TRUE(d["theorem1"]["satisfied"]);
  EXPECT_DOUBLE_EQ(d["theorem1"]["ratio"].get<double>(), 32.0);
  for (const char* key :
       {"errors", "warnings", "unreachable", "slowest_root", "initial_inside_region"}) {
    EXPECT_TRUE(d.contains(key)) << key;
  }
}

TEST_F(CliTest, ValidateNamesTheFieldAndColumnOfAnExpressionError) {
  Write("bad.json", SmallScenario("2*q + 1"));
  const Result r = Guk("validate bad.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /formation/h/0/0: col 3: unknown name 'q'"), std::string::npos)
      << r.err;
  EXPECT_FALSE(nlohmann::json::parse(r.out)["valid"]);
}

// The shared scenario with a second follower that hears robot 1 and the leader, both with
// weight `weight`.
std::string TwoFollowerScenario(double weight) {
  nlohmann::json doc = nlohmann::json::parse(SmallScenario());
  doc["robots"]["initial"].push_back({{"x", -1}, {"y", 0}});
  doc["formation"]["h"].push_back({"-2*cos(t)", "-2*sin(t)", "t"});
  doc["topology"]["edges"] = {{{"from", 1}, {"to", 2}, {"weight", weight}},
                              {{"from", 0}, {"to", 2}, {"weight", weight}}};
  return doc.dump(2);
}

TEST_F(CliTest, ValidateRefusesWeightsWhoseSumOverflowsWithTheEdgesPath) {
  // l̄_22 = 1e308 + 1e308 is not a double: refused where it overflows, not a spectrum that
  // cannot converge.
  Write("overflow.json", TwoFollowerScenario(1e308));
  Result r = Guk("validate overflow.json");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("error: /topology/edges/1/weight: the weights robot 2 hears add up to "
                       "more than the largest double"),
            std::string::npos)
      << r.err;
  const nlohmann::json d = nlohmann::json::parse(r.out);
  EXPECT_FALSE(d["valid"]);
  ASSERT_FALSE(d["errors"].empty()) << r.out;
  EXPECT_EQ(d["errors"][0]["path"], "/topology/edges/1/weight");
  // And `guk run` refuses it as bad input instead of starting a run.
  r = Guk("run overflow.json --out o");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/topology/edges/1/weight"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o/summary.json"));
}

TEST_F(CliTest, ValidateOfAFormationErrorStillComputesTheGraphFacts) {
  nlohmann::json doc = nlohmann::json::parse(TwoFollowerScenario(1));
  doc["formation"]["let"] = {{"R", "sqrt(t"}};
  Write("let.json", doc.dump(2));
  const Result r = Guk("validate let.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /formation/let/R: col "), std::string::npos) << r.err;
  const nlohmann::json d = nlohmann::json::parse(r.out);
  ASSERT_EQ(d["errors"].size(), 1u) << d.dump(2);
  EXPECT_TRUE(d["spanning_tree"]);
  EXPECT_EQ(d["eigenvalues"].size(), 3u) << d.dump(2);
  EXPECT_TRUE(d["theorem1"]["satisfied"]);
  EXPECT_TRUE(d["slowest_root"].is_array());
  for (const auto& warning : d["warnings"]) {
    EXPECT_EQ(warning.get<std::string>().find("graph facts not computed"), std::string::npos)
        << warning;
  }

  // Generated robots and topology: the graph is the parser's expansion of them.
  doc["robots"]["initial"] = {{"generator", {{"kind", "line"}, {"followers", 3}}}};
  doc["topology"] = {{"generator", {{"kind", "chain"}, {"weight", 0.5}, {"leader_weight", 0.5}}}};
  doc["formation"]["h"].push_back({"-3", "0", "0"});
  Write("generated.json", doc.dump(2));
  const Result g = Guk("validate generated.json");
  EXPECT_EQ(g.exit_code, 2);
  const nlohmann::json gd = nlohmann::json::parse(g.out);
  ASSERT_EQ(gd["errors"].size(), 1u) << gd.dump(2);
  EXPECT_EQ(gd["errors"][0]["path"], "/formation/let/R");
  EXPECT_TRUE(gd["spanning_tree"]) << gd.dump(2);
  // A chain of weight 0.5 from the leader: every follower eigenvalue is exactly 0.5.
  ASSERT_EQ(gd["eigenvalues"].size(), 4u) << gd.dump(2);
  for (std::size_t k = 1; k < 4; ++k) EXPECT_EQ(gd["eigenvalues"][k][0], 0.5);
  EXPECT_TRUE(gd["theorem1"]["satisfied"]);
}

TEST_F(CliTest, ValidateExpandedAddsTheExplicitForm) {
  Write("gen.json", R"({"version": 1,
    "robots": {"initial": {"generator": {"kind": "line", "followers": 3}}},
    "topology": {"generator": {"kind": "chain"}},
    "formation": {"h": {"generator": {"kind": "line"}}},
    "gains": {"alpha": 2, "beta": 1}, "sim": {"t_end": 1}})");
  const Result plain = Guk("validate gen.json");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_FALSE(nlohmann::json::parse(plain.out).contains("expanded"));
  const Result r = Guk("validate --expanded gen.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json out = nlohmann::json::parse(r.out);
  EXPECT_TRUE(out["valid"]);
  ASSERT_TRUE(out["expanded"]["robots"]["initial"].is_array()) << r.out;
  EXPECT_EQ(out["expanded"]["robots"]["initial"].size(), 4u);
  EXPECT_EQ(out["expanded"]["topology"]["edges"].size(), 2u);  // 1 → 2 → 3
  EXPECT_EQ(out["expanded"]["formation"]["h"][2][0], "-3");
  // A chain's follower eigenvalues are exactly its weights.
  for (std::size_t k = 1; k < out["eigenvalues"].size(); ++k) {
    EXPECT_EQ(out["eigenvalues"][k], nlohmann::json::array({1.0, 0.0}));
  }
}

TEST_F(CliTest, FrameTimesInTheCsvAreTheDecimals) {
  const Result r = Guk("run paper-fig3 --out o");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = ReadFile(dir_ / "o/samples.csv");
  EXPECT_NE(csv.find("\n121.6,0,"), std::string::npos);
  EXPECT_EQ(csv.find("121.60000000000001"), std::string::npos);
  // Every t is k/10 written with at most one decimal, the way it reads.
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);  // the header
  long rows = 0;
  while (std::getline(lines, line)) {
    const std::string t = line.substr(0, line.find(','));
    const auto dot = t.find('.');
    ASSERT_TRUE(dot == std::string::npos || t.size() - dot == 2) << t;
    ++rows;
  }
  EXPECT_EQ(rows, 4701 * 5);
}

TEST_F(CliTest, InvalidJsonGivesLineAndColumn) {
  Write("broken.json", "{\n  \"version\": 1,\n  \"name\": }\n");
  const Result r = Guk("run broken.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: broken.json: invalid JSON at line 3, column 11"), std::string::npos)
      << r.err;
}

TEST_F(CliTest, ANumberNoDoubleHoldsIsBadInputWithWhereItIs) {
  Write("huge.json", "{\n  \"version\": 1e400\n}\n");
  const Result r = Guk("validate huge.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: huge.json: invalid JSON at line 2, column"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("number overflow parsing '1e400'"), std::string::npos) << r.err;
}

TEST_F(CliTest, UnknownInputAndCommandAreBadInput) {
  Result r = Guk("run no-such-thing");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'no-such-thing' is neither a file nor a preset (presets: circle-arena, "
                       "closing-walls, crossing, obstacle-course, paper-fig3, paper-fig6-delay, "
                       "paper-fig6, paper-fig9, rigid-bar, robust-mass, robust-noise, "
                       "robust-saturation, switching-graph)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(Guk("frobnicate").exit_code, 2);
  EXPECT_EQ(Guk("").exit_code, 2);
  EXPECT_EQ(Guk("run").exit_code, 2);
  EXPECT_EQ(Guk("validate").exit_code, 2);
}

TEST_F(CliTest, EveryCommandHasItsHelpAndNamesAnOptionWithoutItsValue) {
  for (const auto& [command, option] : {std::pair{"run", "--out DIR"},
                                        {"validate", "--expanded"},
                                        {"import", "--db DB"},
                                        {"sweep submit", "--spool DIR"},
                                        {"serve", "--port PORT"}}) {
    const Result help = Guk(std::string(command) + " --help");
    EXPECT_EQ(help.exit_code, 0) << command << "\n" << help.err;
    EXPECT_NE(help.out.find(option), std::string::npos) << command << "\n" << help.out;
  }
  const Result r = Guk("run paper-fig3 --out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: --out needs a value (DIR)"), std::string::npos) << r.err;
}

TEST_F(CliTest, RunWritesSamplesAndSummaryToOutByDefault) {
  Write("small.json", SmallScenario());
  const Result r = Guk("run small.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = ReadFile(dir_ / "out/small/samples.csv");
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line,
            "t,robot,x,y,theta,vx,vy,omega,ex,ey,etheta,e_norm,uce_r,uce_l,uci_r,uci_l,"
            "region_active");
  std::getline(lines, line);
  EXPECT_EQ(line.substr(0, 16), "0,0,0,0,0,0,0,0,");
  int rows = 1;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 21 * 2);  // frames 0, 0.1, …, 2 for two robots

  const nlohmann::json s = nlohmann::json::parse(ReadFile(dir_ / "out/small/summary.json"));
  EXPECT_EQ(s["status"], "completed");
  EXPECT_EQ(s["frames"], 21);
  EXPECT_DOUBLE_EQ(s["t_end"].get<double>(), 2.0);
  EXPECT_GT(s["steps"].get<long>(), 0);
  EXPECT_EQ(s["final_e_norm"].size(), 1u);
  EXPECT_TRUE(s["breach"].is_null());
  EXPECT_TRUE(s["diagnostics"]["valid"]);
  for (const char* key : {"wall_s", "max_e_norm_total", "min_boundary_distance"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
}

TEST_F(CliTest, ASamplesFileThatCannotBeWrittenFailsTheRunAndNamesIt) {
  // The run must not say "completed" over a cut-off file, and writes no summary.json (which
  // would mark the folder whole for the Slurm spool watcher).
  const Result r = RunWithDevFullAt("samples.csv");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("cannot write full/samples.csv: No space left on device"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.out.find("completed"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "full" / "summary.json"));
}

TEST_F(CliTest, ARerunThatFailsLeavesNoSummaryOfTheRunBefore) {
  // The first run's summary.json is removed as the second begins: it would vouch for samples
  // that are no longer there.
  const Result r = RunWithDevFullAt("samples.csv", true);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "full" / "summary.json"));
}

TEST_F(CliTest, ASummaryThatCannotBeWrittenIsNotLeftHalfWritten) {
  // summary.json is written aside and renamed; here the aside file is /dev/full.
  const Result r = RunWithDevFullAt("summary.json.partial");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("cannot write full/summary.json.partial: No space left on device"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "full" / "summary.json"));
  EXPECT_FALSE(fs::is_symlink(dir_ / "full" / "summary.json.partial"));
}

TEST_F(CliTest, ARerunReplacesTheFilesOfTheRunBefore) {
  // A shorter run into the same folder: its own rows and summary, nothing of the longer one,
  // and a hard link to the old samples still holds them (the file is replaced, not rewritten).
  Write("long.json", SmallScenario("2*cos(t)", nlohmann::json::object(), 2));
  Write("short.json", SmallScenario("2*cos(t)", nlohmann::json::object(), 1));
  ASSERT_EQ(Guk("run long.json --out again").exit_code, 0);
  const std::string long_samples = ReadFile(dir_ / "again" / "samples.csv");
  fs::create_hard_link(dir_ / "again" / "samples.csv", dir_ / "long_samples.csv");
  ASSERT_EQ(Guk("run short.json --out again").exit_code, 0);
  std::istringstream lines(ReadFile(dir_ / "again" / "samples.csv"));
  int rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, 1 + 11 * 2);  // the header, frames 0, 0.1, …, 1 for two robots
  const nlohmann::json s = nlohmann::json::parse(ReadFile(dir_ / "again" / "summary.json"));
  EXPECT_EQ(s["frames"], 11);
  EXPECT_EQ(ReadFile(dir_ / "long_samples.csv"), long_samples);
}

TEST_F(CliTest, ABreachedRunExitsOne) {
  // The formation asks for 30 m between two robots in a 20 m wide enforced box: the region
  // only moves the formation as a whole, so it cannot keep both inside.
  Write("breach.json", SmallScenario("30", nlohmann::json::parse(R"({"region": {"enforce": true,
    "outer": {"x": [-10, 10], "y": [-10, 10]}, "inner": {"x": [-9, 9], "y": [-9, 9]}}})"),
                                     20));
  const Result r = Guk("run breach.json --out o");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadFile(dir_ / "o/summary.json"));
  EXPECT_EQ(s["status"], "breached");
  ASSERT_TRUE(s["breach"].is_object());
  // No step stays inside after the last frame: the run ends there, breach at the stall time.
  const double t_breach = s["breach"]["t"].get<double>();
  EXPECT_GE(t_breach, s["t_end"].get<double>());
  EXPECT_LT(t_breach, s["t_end"].get<double>() + 0.1);
  EXPECT_EQ(s["breach"]["robot"], 0);
  EXPECT_GT(s["min_boundary_distance"].get<double>(), 0);
}

TEST_F(CliTest, AStalledIntegrationFailsTheRunInsteadOfRunningOn) {
  // With wheels, the region cannot push a robot sideways: it is pressed against the barrier
  // and the explicit integrator crawls at its stability limit (steps of about 4e-9 s).
  Write("stiff.json", R"json({
  "version": 1, "name": "stiff",
  "robots": {"initial": [{"x": 0, "y": 0, "vx": 0.5, "theta": 0.2}, {"x": 2.7, "y": 0.5, "vx": 1},
                         {"x": -1, "y": -2.6, "vy": -0.8, "theta": -1.2}]},
  "topology": {"edges": [{"from": 1, "to": 2, "weight": 1}],
               "leader": [{"to": 1, "weight": 1}, {"to": 2, "weight": 0.3}]},
  "formation": {"h": [["1", "0.5", "0"], ["-1", "-0.5", "0"]]},
  "gains": {"alpha": 2, "beta": 1, "gamma1": 2, "gamma2": 1},
  "region": {"outer": {"x": [-3, 3], "y": [-3, 3]}, "inner": {"x": [-2.5, 2.5], "y": [-2.5, 2.5]}},
  "sim": {"t_end": 6, "actuation": "wheels"}
})json");
  const Result r = Guk("run stiff.json --out o");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadFile(dir_ / "o/summary.json"));
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("stalled"), std::string::npos) << s["error"];
  EXPECT_LT(s["t_end"].get<double>(), 6.0);
  EXPECT_GE(s["steps"].get<long>(), 200000);
}

TEST_F(CliTest, ANonFiniteStateFailsTheRunWithTheTime) {
  Write("nan.json", SmallScenario("t < 1 ? 0 : sqrt(-1)"));
  const Result r = Guk("run nan.json --out o");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadFile(dir_ / "o/summary.json"));
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("NaN or Inf"), std::string::npos);
  // The cause is named: which expression, which part of its jet, at which t.
  EXPECT_NE(s["error"].get<std::string>().find("the value of /formation/h/0/0 is NaN at t = "),
            std::string::npos)
      << s["error"];
  EXPECT_LE(s["t_end"].get<double>(), 1.0);
}

TEST_F(CliTest, ASweepWritesOneFolderPerPoint) {
  Write("small.json", SmallScenario());
  Write("sweep.json", R"({"kind": "sweep", "scenario": "small.json",
      "points": [{"alpha": 2, "beta": 1}, {"alpha": 4, "beta": 1}]})");
  const Result r = Guk("run sweep.json --out s");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "s/alpha=2,beta=1/samples.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "s/alpha=4,beta=1/summary.json"));
  const nlohmann::json index = nlohmann::json::parse(ReadFile(dir_ / "s/sweep.json"));
  ASSERT_EQ(index.size(), 2u);
  EXPECT_EQ(index[1]["gains"]["alpha"], 4);
}

TEST_F(CliTest, ASweepReadsItsScenarioBesideTheSweepFile) {
  fs::create_directories(dir_ / "sweeps");
  Write("sweeps/small.json", SmallScenario());
  Write("sweeps/sweep.json", R"({"kind": "sweep", "scenario": "small.json",
      "points": [{"gamma1": 2}]})");
  const Result r = Guk("run sweeps/sweep.json --out s");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "s/gamma1=2/samples.csv"));
}

TEST_F(CliTest, ASweepPointWithABadGainValueIsReportedAtThePoint) {
  Write("sweep.json", R"({"kind": "sweep", "scenario": "paper-fig6",
      "points": [{"alpha": 2, "beta": 1}, {"alpha": -1}]})");
  const Result r = Guk("run sweep.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /points/1/alpha: must be > 0, got -1"), std::string::npos) << r.err;
}

TEST_F(CliTest, ASweepWithAnUnknownGainIsBadInput) {
  Write("sweep.json", R"({"kind": "sweep", "scenario": "paper-fig3",
      "points": [{"alpha": 2, "kappa": 1}]})");
  const Result r = Guk("run sweep.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: /points/0/kappa: unknown gain 'kappa'"), std::string::npos) << r.err;
}

}  // namespace
