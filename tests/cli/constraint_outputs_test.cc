// What `guk run` writes about constraints given as data: the breach names its constraint in a
// field of its own, and samples.csv carries per-constraint columns (docs/cli.md) whose values
// are recomputed here from the positions of the same rows.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_fixture.h"
#include "tests/support/small_scenario.h"

namespace {

namespace fs = std::filesystem;

using guk::testing::ReadFile;

class ConstraintOutputsTest : public guk::testing::CliFixture {
 protected:
  ConstraintOutputsTest() : CliFixture("guk_constraint_outputs_") {}

  nlohmann::json Preset(const std::string& name) {
    return nlohmann::json::parse(ReadFile(GUK_SOURCE_DIR "/engine/presets/" + name + ".json"));
  }
};

// samples.csv as a header and rows of cells, by column name.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  std::size_t Column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << "no column " << name;
    return static_cast<std::size_t>(it - header.begin());
  }
  double Number(std::size_t row, const std::string& name) const {
    return std::strtod(rows[row][Column(name)].c_str(), nullptr);
  }
};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

Csv ReadCsv(const fs::path& path) {
  Csv csv;
  std::istringstream lines(ReadFile(path));
  std::string line;
  std::getline(lines, line);
  csv.header = Split(line);
  while (std::getline(lines, line)) csv.rows.push_back(Split(line));
  return csv;
}

constexpr const char* kFixedHeader =
    "t,robot,x,y,theta,vx,vy,omega,ex,ey,etheta,e_norm,uce_r,uce_l,uci_r,uci_l,region_active";

TEST_F(ConstraintOutputsTest, ABreachOfAConstraintNamesItInTheSummarysBreach) {
  // At level region a separation can only move the formation as a whole, which leaves every
  // pair distance as it is: the crossing robots come closer than its outer bound 0.4.
  nlohmann::json doc = Preset("crossing");
  doc["constraints"][0]["level"] = "region";
  Write("crossing.json", doc.dump());
  const guk::testing::CliResult r = Guk("run crossing.json --out o");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadFile(dir_ / "o/summary.json"));
  EXPECT_EQ(s["status"], "breached");
  ASSERT_TRUE(s["breach"].is_object()) << s.dump();
  EXPECT_EQ(s["breach"]["constraint"], "spacing");
  const int robot = s["breach"]["robot"].get<int>();
  EXPECT_GE(robot, 1);  // a follower: the separation covers the followers
  EXPECT_LE(robot, 4);
  EXPECT_NE(s["error"].get<std::string>().find("robot " + std::to_string(robot)), std::string::npos)
      << s["error"];
  EXPECT_NE(s["error"].get<std::string>().find("constraint 'spacing'"), std::string::npos)
      << s["error"];
}

TEST_F(ConstraintOutputsTest, TheBoxsBreachHasNoConstraintField) {
  // 30 m apart in an enforced box 20 m wide: the box breaches.
  nlohmann::json doc = guk::test_support::SmallScenarioDocument();
  doc["formation"]["h"][0][0] = "30";
  doc["sim"]["t_end"] = 20;
  doc["region"] = nlohmann::json::parse(R"({"enforce": true, "outer": {"x": [-10, 10],
    "y": [-10, 10]}, "inner": {"x": [-9, 9], "y": [-9, 9]}})");
  Write("box.json", doc.dump());
  EXPECT_EQ(Guk("run box.json --out o").exit_code, 1);
  const nlohmann::json s = nlohmann::json::parse(ReadFile(dir_ / "o/summary.json"));
  ASSERT_TRUE(s["breach"].is_object()) << s.dump();
  EXPECT_EQ(s["breach"].size(), 2u) << s["breach"];  // {t, robot}, as without constraints
}

TEST_F(ConstraintOutputsTest, TheCsvOfAScenarioWithoutConstraintsHasTheFixedHeader) {
  nlohmann::json doc = Preset("circle-arena");
  doc.erase("constraints");
  doc["sim"]["t_end"] = 1;
  Write("free.json", doc.dump());
  ASSERT_EQ(Guk("run free.json --out o").exit_code, 0);
  const std::string csv = ReadFile(dir_ / "o/samples.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), kFixedHeader);
  for (const auto& row : ReadCsv(dir_ / "o/samples.csv").rows) ASSERT_EQ(row.size(), 17u);
}

TEST_F(ConstraintOutputsTest, CircleArenasColumnsAreTheMarginAndActivityOfTheDisc) {
  // g = hypot(x - 10, y) below 16 (outer), acting past 15.5 (inner), for every robot: the margin
  // of a frame is 16 − the largest g, and the constraint acts when some g is past 15.5.
  nlohmann::json doc = Preset("circle-arena");
  doc["sim"]["t_end"] = 120;
  Write("arena.json", doc.dump());
  ASSERT_EQ(Guk("run arena.json --out o").exit_code, 0);
  const Csv csv = ReadCsv(dir_ / "o/samples.csv");
  ASSERT_EQ(csv.header.size(), 19u);
  EXPECT_EQ(csv.header[17], "c_arena_active");
  EXPECT_EQ(csv.header[18], "c_arena_margin");
  std::map<std::string, std::vector<std::size_t>> frames;  // t → its rows
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    ASSERT_EQ(csv.rows[k].size(), 19u) << k;
    frames[csv.rows[k][0]].push_back(k);
  }
  ASSERT_EQ(frames.size(), 1201u);
  int active_frames = 0, compared = 0;
  double smallest_margin = 1e9;
  for (const auto& [t, rows] : frames) {
    double max_g = 0;
    for (const std::size_t k : rows) {
      max_g = std::max(max_g, std::hypot(csv.Number(k, "x") - 10, csv.Number(k, "y")));
    }
    const std::string active = csv.rows[rows[0]][17];
    for (const std::size_t k : rows) {
      // The frame's values on every row of the frame.
      EXPECT_EQ(csv.rows[k][17], active);
      EXPECT_EQ(csv.rows[k][18], csv.rows[rows[0]][18]);
    }
    const double margin = csv.Number(rows[0], "c_arena_margin");
    EXPECT_NEAR(margin, 16 - max_g, 1e-12) << "t = " << t;
    smallest_margin = std::min(smallest_margin, margin);
    if (std::abs(max_g - 15.5) > 1e-9) {  // activity sampled at this frame's state
      EXPECT_EQ(active, max_g > 15.5 ? "1" : "0") << "t = " << t << ", largest g " << max_g;
      ++compared;
    }
    if (active == "1") ++active_frames;
  }
  EXPECT_GT(compared, 1100);
  // The disc pushed back (some frames active) and held (every margin positive).
  EXPECT_GT(active_frames, 0);
  EXPECT_GT(smallest_margin, 0);
  EXPECT_LT(smallest_margin, 0.5);
  const nlohmann::json s = nlohmann::json::parse(ReadFile(dir_ / "o/summary.json"));
  EXPECT_EQ(s["constraints"][0]["frames_active"].get<int>(), active_frames);
  EXPECT_DOUBLE_EQ(s["constraints"][0]["min_margin"].get<double>(), smallest_margin);
}

TEST_F(ConstraintOutputsTest, AnEqualitysColumnIsItsAbsolutePhiAndItAlwaysActs) {
  // rigid-bar: φ = hypot(x[2] − x[1], y[2] − y[1]) − 2.5.
  nlohmann::json doc = Preset("rigid-bar");
  doc["sim"]["t_end"] = 10;
  Write("bar.json", doc.dump());
  ASSERT_EQ(Guk("run bar.json --out o").exit_code, 0);
  const Csv csv = ReadCsv(dir_ / "o/samples.csv");
  ASSERT_EQ(csv.header.size(), 19u);
  EXPECT_EQ(csv.header[17], "c_bar_active");
  EXPECT_EQ(csv.header[18], "c_bar_abs_phi");
  const std::size_t robots = 5;
  ASSERT_EQ(csv.rows.size(), 101 * robots);
  double largest = 0;
  for (std::size_t k = 0; k < csv.rows.size(); k += robots) {
    const double phi = std::hypot(csv.Number(k + 2, "x") - csv.Number(k + 1, "x"),
                                  csv.Number(k + 2, "y") - csv.Number(k + 1, "y")) -
                       2.5;
    EXPECT_NEAR(csv.Number(k, "c_bar_abs_phi"), std::abs(phi), 1e-12) << csv.rows[k][0];
    EXPECT_EQ(csv.rows[k][17], "1");
    largest = std::max(largest, std::abs(phi));
  }
  EXPECT_GT(largest, 0.1);  // the bar starts away from 2.5 m: the column is not all zeros
}

TEST_F(ConstraintOutputsTest, NamesThatAreNotWordsBecomeAsciiColumnsAndStayDistinct) {
  nlohmann::json doc = Preset("circle-arena");
  doc["sim"]["t_end"] = 0.2;
  nlohmann::json second = doc["constraints"][0];
  doc["constraints"][0]["name"] = "the arena";
  second["name"] = "the-arena";
  second["outer"] = {nullptr, 17};
  second["inner"] = {nullptr, 16.5};
  doc["constraints"].push_back(second);
  Write("names.json", doc.dump());
  ASSERT_EQ(Guk("run names.json --out o").exit_code, 0);
  const std::string csv = ReadFile(dir_ / "o/samples.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            std::string(kFixedHeader) +
                ",c_the_arena_active,c_the_arena_margin,c_the_arena_1_active,c_the_arena_1_margin");
}

}  // namespace
