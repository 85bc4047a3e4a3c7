// `guk import` of a spool folder that was not left as `guk run --point` leaves it: every
// point's output is checked against the point's scenario in sweep.json before it is stored, a
// point that fails the check is stored failed with the reason and the import goes on, and no
// file of the spool (a FIFO, a symlink to a device, a hostile summary.json) can crash, hang or
// exhaust the import. The points are run here with `guk run SWEEP --point K`, as a Slurm task
// runs them (tests/slurm runs the same through a real cluster).

#include <sys/stat.h>

#include <cstdlib>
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

// The shared three robots; t_end as given (10 t_end + 1 frames).
json Scenario(double t_end) { return guk::test_support::ThreeRobotScenario(t_end); }

// A sweep of the scenario at α 20, 30, 40, its points written out as a spool's sweep.json is.
json GainsSweep(double t_end) {
  return {{"kind", "sweep"},
          {"name", "gains"},
          {"scenario", Scenario(t_end)},
          {"points", {{{"alpha", 20}}, {{"alpha", 30}}, {{"alpha", 40}}}}};
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) out += line + '\n';
  return out;
}

class ImportCliTest : public guk::testing::CliFixture {
 protected:
  ImportCliTest() : CliFixture("guk_import_cli_") {}

  fs::path spool() const { return dir_ / "spool"; }
  fs::path point(int k) const { return spool() / "points" / std::to_string(k); }

  // FOLDER/sweep.json, and `guk run FOLDER/sweep.json --point K --out FOLDER/points/K` for each
  // point given.
  void Spool(const fs::path& folder, const json& sweep, const std::vector<int>& points) {
    fs::create_directories(folder / "points");
    std::ofstream(folder / "sweep.json") << sweep.dump() << '\n';
    for (int k : points) {
      const Result r =
          Guk("run '" + (folder / "sweep.json").string() + "' --point " + std::to_string(k) +
              " --out '" + (folder / "points" / std::to_string(k)).string() + "'");
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }

  // `guk import spool --db guk.db`, stopped after 60 s (exit code 124) if it hangs.
  Result Import() {
    const std::string command = "cd '" + dir_.string() +
                                "' && timeout 60 '" GUK_BINARY
                                "' import spool --db guk.db >stdout.txt 2>stderr.txt";
    const int status = std::system(command.c_str());
    return {WEXITSTATUS(status), ReadFile(dir_ / "stdout.txt"), ReadFile(dir_ / "stderr.txt")};
  }

  // The database's answer to one query, as sqlite3 prints it (a|b per row).
  std::string Sql(const std::string& query) {
    const std::string command =
        "cd '" + dir_.string() + "' && sqlite3 -readonly guk.db \"" + query + "\" >sql.txt 2>&1";
    EXPECT_EQ(std::system(command.c_str()), 0) << ReadFile(dir_ / "sql.txt");
    return ReadFile(dir_ / "sql.txt");
  }
  std::string RunStatuses() { return Sql("SELECT status, count(*) FROM runs GROUP BY status"); }
  std::string PointError(int k) {
    return Sql("SELECT state || ': ' || error FROM slurm_points WHERE point = " +
               std::to_string(k));
  }

  // The summary.json of point k with one member set (written aside and renamed, as guk run does).
  void SetSummary(int k, const std::string& text) {
    std::ofstream(point(k) / "summary.json.partial") << text;
    fs::rename(point(k) / "summary.json.partial", point(k) / "summary.json");
  }
};

TEST_F(ImportCliTest, AGridSweepIsStoredWithTheParametersOfEveryPoint) {
  const json sweep = {{"kind", "sweep"},
                      {"name", "grid"},
                      {"scenario", Scenario(2)},
                      {"grid", {{"alpha", {1, 2}}, {"beta", {1, 3}}}}};
  Spool(spool(), sweep, {0, 1, 2, 3});
  const Result r = Import();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("imported 4 point(s), 0 already there, 0 not finished, 0 failed"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(json::parse(Sql("SELECT points FROM sweeps")),
            json::parse(R"([{"alpha": 1, "beta": 1}, {"alpha": 1, "beta": 3},
                            {"alpha": 2, "beta": 1}, {"alpha": 2, "beta": 3}])"));
  EXPECT_EQ(RunStatuses(), "completed|4\n");
  EXPECT_EQ(Sql("SELECT json_extract(scenario, '$.gains.beta') FROM runs ORDER BY id"),
            "1\n3\n1\n3\n");
}

TEST_F(ImportCliTest, AnotherScenariosOutputFailsItsPointAndTheImportGoesOn) {
  // Point 0 holds what an earlier sweep's point 0 left (α 20 as here, but t_end 5.5: 56 frames);
  // the sweep's scenario ends at t = 5 (51 frames, lines 2 to 154). Point 1 (α 30) holds the
  // output of α 20 at t_end 5: as many frames at the same instants, from other gains.
  Spool(dir_ / "longer", GainsSweep(5.5), {0});
  Spool(dir_ / "other-gains", GainsSweep(5), {0});
  Spool(spool(), GainsSweep(5), {2});
  for (const auto& [from, k] : {std::pair{"longer", 0}, std::pair{"other-gains", 1}}) {
    fs::create_directories(point(k));
    for (const char* name : {"samples.csv", "summary.json"}) {
      fs::copy_file(dir_ / from / "points" / "0" / name, point(k) / name);
    }
  }
  const Result r = Import();
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("imported 1 point(s), 0 already there, 0 not finished, 2 failed"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.err.find("point 0 failed: "), std::string::npos) << r.err;
  EXPECT_NE(
      PointError(0).find("points/0/samples.csv:155: more frames than the 51 the scenario makes"),
      std::string::npos)
      << PointError(0);
  EXPECT_NE(PointError(1).find("at t = 0, but the point's scenario starts at"), std::string::npos)
      << PointError(1);
  EXPECT_EQ(RunStatuses(), "completed|1\n");
  EXPECT_EQ(Sql("SELECT frames, json_extract(scenario, '$.gains.alpha') FROM runs ORDER BY id"),
            "51|40\n");
}

TEST_F(ImportCliTest, SamplesThatAreNotTheScenariosFramesFailTheirPoint) {
  Spool(spool(), GainsSweep(5), {0, 1, 2});
  // Point 0: frames 1 and 2 swapped (t falls).
  std::vector<std::string> lines = Lines(ReadFile(point(0) / "samples.csv"));
  for (int r = 0; r < 3; ++r) std::swap(lines[1 + 3 + r], lines[1 + 6 + r]);
  std::ofstream(point(0) / "samples.csv") << Joined(lines);
  // Point 1: its rows written 1 000 times over (the file is far longer than 51 frames can be).
  lines = Lines(ReadFile(point(1) / "samples.csv"));
  {
    std::ofstream out(point(1) / "samples.csv");
    out << lines[0] << '\n';
    for (int copy = 0; copy < 1000; ++copy) {
      for (std::size_t k = 1; k < lines.size(); ++k) out << lines[k] << '\n';
    }
  }
  // Point 2: its last frame missing although the run completed.
  lines = Lines(ReadFile(point(2) / "samples.csv"));
  lines.resize(lines.size() - 3);
  std::ofstream(point(2) / "samples.csv") << Joined(lines);

  const Result r = Import();
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(PointError(0).find("samples.csv:5: t = 0.2, but the scenario's frame 1 is at t = 0.1"),
            std::string::npos)
      << PointError(0);
  EXPECT_NE(PointError(1).find("bytes that the scenario's 51 frames of 3 robots can take"),
            std::string::npos)
      << PointError(1);
  EXPECT_NE(PointError(2).find("50 frames of a completed run, the scenario makes 51"),
            std::string::npos)
      << PointError(2);
  EXPECT_EQ(Sql("SELECT count(*) FROM runs"), "0\n");
}

TEST_F(ImportCliTest, ANaNInARowFailsItsPointWithTheLineAndLeavesNoRunRunning) {
  Spool(spool(), GainsSweep(5), {0, 1, 2});
  std::vector<std::string> lines = Lines(ReadFile(point(0) / "samples.csv"));
  // Line 8: frame 2, the leader; its x (the third cell) becomes nan.
  const std::size_t second = lines[7].find(',', lines[7].find(',') + 1);
  const std::size_t third = lines[7].find(',', second + 1);
  lines[7] = lines[7].substr(0, second + 1) + "nan" + lines[7].substr(third);
  std::ofstream(point(0) / "samples.csv") << Joined(lines);
  const Result r = Import();
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(PointError(0).find("samples.csv:8: x 'nan' is not a finite number"), std::string::npos)
      << PointError(0);
  EXPECT_EQ(RunStatuses(), "completed|2\n");
}

TEST_F(ImportCliTest, AHostileSummaryFailsItsPointWithoutCrashingTheImport) {
  Spool(spool(), GainsSweep(5), {0, 1, 2});
  SetSummary(0, std::string(100000, '['));
  // A summary nested 10 000 deep inside: deeper than SQLite's json_valid accepts (1 000).
  json summary = json::parse(ReadFile(point(1) / "summary.json"));
  std::string deep = std::string(10000, '[') + std::string(10000, ']');
  std::string text = summary.dump();
  text.insert(1, "\"deep\": " + deep + ", ");
  SetSummary(1, text);
  const Result r = Import();
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(PointError(0).find("summary.json: JSON nesting deeper than 64 levels at line 1"),
            std::string::npos)
      << PointError(0);
  EXPECT_NE(PointError(1).find("summary.json: JSON nesting deeper than 64 levels"),
            std::string::npos)
      << PointError(1);
  EXPECT_EQ(RunStatuses(), "completed|1\n");

  // A summary of the wrong types: each names its member.
  SetSummary(0, R"({"status": 3, "frames": 51, "t_end": 5})");
  summary["frames"] = "51";
  SetSummary(1, summary.dump());
  EXPECT_EQ(Import().exit_code, 1);
  EXPECT_NE(PointError(0).find("summary.json at /status: must be a string, got number"),
            std::string::npos)
      << PointError(0);
  EXPECT_NE(PointError(1).find("summary.json at /frames: must be an integer, got string"),
            std::string::npos)
      << PointError(1);
}

TEST_F(ImportCliTest, AFifoOrADeviceInAPointFailsItAtOnce) {
  Spool(spool(), GainsSweep(5), {1, 2});
  // Point 0: samples.csv a FIFO nobody writes; point 1: samples.csv a symlink to /dev/zero.
  fs::create_directories(point(0));
  ASSERT_EQ(::mkfifo((point(0) / "samples.csv").c_str(), 0600), 0);
  fs::copy_file(point(1) / "summary.json", point(0) / "summary.json");
  fs::remove(point(1) / "samples.csv");
  fs::create_symlink("/dev/zero", point(1) / "samples.csv");
  const Result r = Import();
  EXPECT_EQ(r.exit_code, 1) << "124: guk import hung\n" << r.out << r.err;
  EXPECT_NE(PointError(0).find("points/0/samples.csv: is not a regular file"), std::string::npos)
      << PointError(0);
  EXPECT_NE(PointError(1).find("points/1/samples.csv: is a symlink"), std::string::npos)
      << PointError(1);
  EXPECT_EQ(RunStatuses(), "completed|1\n");
}

}  // namespace
