#pragma once

// The fixture of the API tests: a folder per test with a web root (and a secret file beside
// it), the server started on demand, and small scenarios that run in milliseconds.

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/api/api_client.h"
#include "tests/support/small_scenario.h"

namespace guk::apitest {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Two robots, the leader on a reference path; t_end and dt_out as given.
inline std::string SmallScenario(double t_end = 2, const std::string& name = "small") {
  nlohmann::json doc = test_support::SmallScenarioDocument();
  doc["sim"]["t_end"] = t_end;
  doc["name"] = name;
  return doc.dump();
}

// n followers in a chain behind the leader, on a circle: frames of n + 1 robots.
inline std::string ChainScenario(int n, double t_end) {
  nlohmann::json doc = {{"version", 1}, {"name", "chain"}};
  nlohmann::json initial = nlohmann::json::array({{{"x", 0}, {"y", 0}}});
  nlohmann::json edges = nlohmann::json::array();
  nlohmann::json h = nlohmann::json::array();
  for (int i = 1; i <= n; ++i) {
    initial.push_back({{"x", 0.1 * i}, {"y", -0.05 * i}});
    if (i > 1) edges.push_back({{"from", i - 1}, {"to", i}, {"weight", 1}});
    const std::string angle = std::to_string(6.283185307179586 * i / n);
    h.push_back({"3*cos(" + angle + ")", "3*sin(" + angle + ")", "0"});
  }
  doc["robots"] = {{"initial", initial}};
  doc["topology"] = {{"edges", edges}, {"leader", {{{"to", 1}, {"weight", 1}}}}};
  doc["leader"] = {{"q", {"0.1*t", "0", "0"}}};
  doc["formation"] = {{"h", h}};
  doc["gains"] = {{"alpha", 2}, {"beta", 1}};
  doc["sim"] = {{"t_end", t_end}, {"dt_out", 0.1}};
  return doc.dump();
}

inline std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline bool IsFinished(const std::string& status) {
  static const std::set<std::string> finished = {"completed", "failed", "breached", "cancelled",
                                                 "interrupted"};
  return finished.contains(status);
}

class ApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("guk_api_" + std::to_string(::getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "web" / "sub");
    std::ofstream(dir_ / "web" / "index.html") << "<!doctype html><title>guk</title>\n";
    std::ofstream(dir_ / "web" / "app.js") << "export const x = 1;\n";
    std::ofstream(dir_ / "web" / "lib.mjs") << "export default 2;\n";
    std::ofstream(dir_ / "web" / "style.css") << "body { margin: 0 }\n";
    std::ofstream(dir_ / "web" / "sub" / "index.html") << "sub page\n";
    std::ofstream(dir_ / "secret.txt") << "TOP SECRET\n";
    fs::create_symlink(dir_ / "secret.txt", dir_ / "web" / "leak.txt");
  }
  void TearDown() override {
    server_.reset();
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  // The database lives in a folder the server has to create.
  fs::path db() const { return dir_ / "data" / "guk.db"; }
  void Start(const std::vector<std::string>& args = {}) {
    server_ = std::make_unique<ServerProcess>(db(), dir_ / "web", args);
  }
  unsigned short port() const { return server_->port(); }

  std::int64_t CreateRun(const std::string& body) {
    const HttpResult r = Post(port(), "/api/runs", body);
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", std::int64_t{0});
  }

  // Polls GET /api/runs/ID until the run has finished (or 30 s pass).
  nlohmann::json WaitFinished(std::int64_t id) {
    nlohmann::json run;
    for (int k = 0; k < 3000; ++k) {
      run = Get(port(), "/api/runs/" + std::to_string(id)).json();
      if (run.is_object() && IsFinished(run.value("status", ""))) return run;
      std::this_thread::sleep_for(10ms);
    }
    ADD_FAILURE() << "run " << id << " did not finish: " << run.dump();
    return run;
  }

  // `guk run` of the same scenario text; returns its samples.csv.
  std::string GukRunCsv(const std::string& scenario) {
    std::ofstream(dir_ / "s.json") << scenario;
    const std::string command = "'" GUK_BINARY "' run '" + (dir_ / "s.json").string() +
                                "' --out '" + (dir_ / "cli").string() + "' >/dev/null 2>&1";
    EXPECT_NE(std::system(command.c_str()), -1);
    return ReadFile(dir_ / "cli" / "samples.csv");
  }

  fs::path dir_;
  std::unique_ptr<ServerProcess> server_;
};

}  // namespace guk::apitest
