// A run's samples stored in compressed blocks (server/storage/frame_blob.h) through the real
// `guk serve`: every preset's CSV comes back byte for byte.

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

// The first number the sqlite3 shell prints for the query on the server's database.
long long QueryNumber(const fs::path& db, const std::string& sql) {
  const std::string command = "sqlite3 -readonly '" + db.string() + "' '" + sql + "'";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  long long value = -1;
  if (std::fscanf(pipe, "%lld", &value) != 1) value = -1;
  pclose(pipe);
  return value;
}

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

// `guk run`'s CSV cut to the columns of `header`, in that order: it also writes what the
// server does not store (a constraint's columns, the applied wheel torques ua_r, ua_l).
std::string ColumnsOf(const std::string& csv, const std::string& header) {
  std::stringstream in(csv);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = SplitCommas(line);
  std::vector<std::size_t> keep;
  for (const std::string& wanted : SplitCommas(header)) {
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == wanted) keep.push_back(k);
    }
  }
  std::string out = header + "\n";
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCommas(line);
    for (std::size_t k = 0; k < keep.size(); ++k) {
      out += (k ? "," : "") + (keep[k] < cells.size() ? cells[keep[k]] : "?");
    }
    out += "\n";
  }
  return out;
}

TEST_F(ApiTest, EveryPresetsCsvReadBackFromItsBlocksIsByteIdenticalToGukRun) {
  Start();
  const fs::path presets = fs::path(GUK_SOURCE_DIR) / "engine" / "presets";
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(presets)) {
    const std::string text = ReadFile(entry.path());
    if (json::parse(text).value("kind", "") == "sweep") continue;  // paper-fig9: not a run
    const std::string name = entry.path().stem().string();
    const std::int64_t id = CreateRun(json{{"preset", name}}.dump());
    const json run = WaitFinished(id);
    ASSERT_TRUE(run["status"] == "completed" || run["status"] == "breached") << name;
    const std::string where = " WHERE run_id = " + std::to_string(id);
    // The run's last frames are sealed once its end is stored.
    for (int k = 0; k < 500 && QueryNumber(db(), "SELECT COUNT(*) FROM samples" + where) != 0;
         ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_EQ(QueryNumber(db(), "SELECT COUNT(*) FROM samples" + where), 0) << name;
    EXPECT_EQ(QueryNumber(db(), "SELECT SUM(frames) FROM sample_blocks" + where),
              run["frames"].get<long long>())
        << name;
    const HttpResult csv = Get(port(), "/api/runs/" + std::to_string(id) + "/samples?format=csv");
    ASSERT_EQ(csv.status, 200) << name;
    const std::string header = csv.body.substr(0, csv.body.find('\n'));
    EXPECT_EQ(header.find("c_"), std::string::npos) << name << ": " << header;
    EXPECT_TRUE(csv.body == ColumnsOf(GukRunCsv(text), header))
        << name << ": the CSV differs from guk run's";
    ++checked;
  }
  EXPECT_EQ(checked, 12) << "every preset but the sweep paper-fig9";
}

}  // namespace
}  // namespace guk::apitest
