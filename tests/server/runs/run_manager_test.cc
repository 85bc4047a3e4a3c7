// The run manager with a real writer on a temporary database: the log line of a finished run
// tells its final frame count and t, the ones stored, not those of an earlier snapshot.

#include "server/runs/run_manager.h"

#include <chrono>
#include <iostream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "engine/scenario.h"
#include "engine/scenario/scenario_json.h"
#include "server/request_log.h"
#include "tests/server/temp_db.h"
#include "tests/support/small_scenario.h"

namespace guk::runs {
namespace {

using namespace std::chrono_literals;

// The shared two robots, 2 s at dt_out 0.1: 21 frames, computed well within one 20 ms slice,
// so the run's only snapshot before its end is the one of frame 0.
const std::string kScenario = test_support::SmallScenarioDocument().dump();

// std::cerr into a string while it lives (the server log writes there).
class CaptureStderr {
 public:
  CaptureStderr() : previous_(std::cerr.rdbuf(text_.rdbuf())) {}
  ~CaptureStderr() { std::cerr.rdbuf(previous_); }
  std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::streambuf* previous_;
};

TEST(RunManager, TheFinishedLineTellsTheFinalFramesAndTime) {
  storage::TempDb db;
  storage::StoreWriter writer(db.path());
  CaptureStderr captured;
  log::Enable(true);
  std::int64_t id = 0;
  {  // the manager's pool is joined at the end of this block: nothing writes to the log after
    RunManager manager(ManagerOptions{}, writer);
    ParseResult parsed = ParseScenario(nlohmann::json::parse(kScenario));
    ASSERT_TRUE(parsed.scenario);
    RunSpec spec;
    spec.row.name = "small";
    spec.row.scenario = kScenario;
    spec.row.robots = 2;
    spec.scenario = std::move(*parsed.scenario);
    spec.document = nlohmann::json::parse(kScenario);
    auto reservation = manager.Reserve(1);
    ASSERT_TRUE(reservation);
    id = manager.Submit(*reservation, std::move(spec))->id();
    // The line is written before the manager forgets the run.
    for (int k = 0; k < 3000 && manager.Find(id); ++k) std::this_thread::sleep_for(10ms);
    ASSERT_FALSE(manager.Find(id)) << "the run did not finish within 30 s";
  }
  log::Enable(false);
  const std::string expected =
      "run " + std::to_string(id) + " (batch) completed: 21 frames to t = 2";
  EXPECT_NE(captured.text().find(expected), std::string::npos) << captured.text();
}

}  // namespace
}  // namespace guk::runs
