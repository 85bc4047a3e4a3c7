// The sweep summary table (engine/scenario/sweep_summary.h): one table, written as CSV
// (summary.csv, ?format=csv) and as JSON (?format=json) with the same columns and the same values.

#include "engine/scenario/sweep_summary.h"

#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace guk {
namespace {

using nlohmann::json;

std::vector<SweepSummaryRow> Rows() {
  std::vector<SweepSummaryRow> rows;
  rows.push_back({0,
                  {{"alpha", 2}, {"beta", 0.5}},
                  11,
                  "completed",
                  {{"final_e_norm_total", 1.25e-9},
                   {"max_e_norm_total", 20.5},
                   {"settling_time", 12.3},
                   {"min_boundary_distance", 0.1 + 0.2},
                   {"breach", nullptr},
                   {"region_active_frames", 52},
                   {"max_abs_uce", 1.5},
                   {"max_abs_uci", 0.25},
                   {"steps", 8830},
                   {"wall_s", 0.5}}});
  rows.push_back({1,
                  {{"alpha", 4}, {"beta", 0.5}},
                  12,
                  "breached",
                  {{"final_e_norm_total", 3.0},
                   {"max_e_norm_total", 21},
                   {"settling_time", nullptr},
                   {"min_boundary_distance", -1.2089},
                   {"breach", {{"t", 3.9}, {"robot", 2}}},
                   {"steps", 100}}});
  rows.push_back({2, {{"alpha", 8}, {"beta", 0.5}}, std::nullopt, "pending", nullptr});
  return rows;
}

// A CSV line into its cells (a quoted cell may hold commas and doubled quotes).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted && c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
      cells.back() += '"';
      ++k;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

std::vector<std::vector<std::string>> CsvCells(const std::string& csv) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) out.push_back(SplitCsv(line));
  return out;
}

TEST(SweepSummaryTest, TheCsvHasTheColumnsAndValuesOfTheJson) {
  const auto rows = Rows();
  const json table = SweepSummaryJson(rows);
  const auto csv = CsvCells(SweepSummaryCsv(rows));
  ASSERT_EQ(csv.size(), rows.size() + 1);
  std::vector<std::string> columns;
  for (const json& c : table["columns"]) columns.push_back(c.get<std::string>());
  EXPECT_EQ(csv[0], columns);
  EXPECT_EQ(table["parameters"], json({"alpha", "beta"}));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const json& row = table["rows"][r];
    ASSERT_EQ(csv[r + 1].size(), columns.size()) << "row " << r;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const bool parameter = c >= 1 && c <= 2;
      const json value = parameter ? row["params"][columns[c]] : row[columns[c]];
      const std::string text = csv[r + 1][c];
      if (value.is_null()) {
        EXPECT_EQ(text, "") << columns[c] << " of row " << r;
      } else if (value.is_string()) {
        EXPECT_EQ(text, value.get<std::string>()) << columns[c];
      } else {
        // Numbers in shortest round-trip form: they read back to the JSON's value exactly.
        EXPECT_EQ(json::parse(text), value) << columns[c] << " of row " << r << ": " << text;
      }
    }
  }
}

TEST(SweepSummaryTest, FiguresBreachesAndCountsAreRead) {
  const json table = SweepSummaryJson(Rows());
  EXPECT_EQ(table["rows"][0]["min_boundary_distance"], 0.1 + 0.2);
  EXPECT_EQ(table["rows"][1]["breach_t"], 3.9);
  EXPECT_EQ(table["rows"][1]["breach_robot"], 2);
  EXPECT_TRUE(table["rows"][0]["breach_t"].is_null());
  EXPECT_TRUE(table["rows"][2]["run"].is_null());
  EXPECT_TRUE(table["rows"][2]["final_e_norm_total"].is_null());
  EXPECT_EQ(table["counts"], json({{"completed", 1}, {"breached", 1}, {"pending", 1}}));
  EXPECT_EQ(table["points"], 3);
  EXPECT_EQ(table["finished"], 2);
  EXPECT_EQ(table["inside"], 1);
  EXPECT_EQ(table["inside_fraction"], 0.5);
}

TEST(SweepSummaryTest, AListValueIsOneQuotedCell) {
  std::vector<SweepSummaryRow> rows = {
      {0, {{"initial.position", {{0.5, -0.25}, {1, 0}}}}, 3, "completed", {{"steps", 7}}}};
  const std::string csv = SweepSummaryCsv(rows);
  EXPECT_TRUE(csv.starts_with("point,initial.position,run,status,final_e_norm_total,")) << csv;
  EXPECT_NE(csv.find("\n0,\"[[0.5,-0.25],[1,0]]\",3,completed,"), std::string::npos) << csv;
  const auto cells = CsvCells(csv);
  EXPECT_EQ(json::parse(cells[1][1]), rows[0].params["initial.position"]);
}

}  // namespace
}  // namespace guk
