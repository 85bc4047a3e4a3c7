// Noise through the server: a run with seeded disturbance and sensor noise gives the same bytes
// live, in batch, in a replay and from `guk run`; another seed gives others.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

json NoisyScenario(long sensing_seed) {
  json doc = json::parse(SmallScenario(3, "noisy"));
  doc["disturbance"] = {{"force", {"0.05*sin(t + i)", "0", "0.01"}},
                        {"noise", {{"sigma", {0.02, 0.02, 0.005}}, {"seed", 7}}}};
  doc["sensing"] = {
      {"noise",
       {{"position", 0.01}, {"heading", 0.002}, {"velocity", 0.01}, {"seed", sensing_seed}}},
      {"delay", 2}};
  return doc;
}

TEST_F(ApiTest, ANoisyRunHasTheSameBytesLiveInBatchInAReplayAndFromGukRun) {
  Start();
  const json scenario = NoisyScenario(3);
  const auto csv_of = [this](std::int64_t id) {
    EXPECT_EQ(WaitFinished(id)["status"], "completed") << id;
    return Get(port(), "/api/runs/" + std::to_string(id) + "/samples?format=csv").body;
  };
  const std::int64_t live =
      CreateRun(json{{"scenario", scenario}, {"mode", "live"}, {"speed", 100}}.dump());
  const std::string live_csv = csv_of(live);
  ASSERT_NE(live_csv.find('\n'), std::string::npos);
  const std::int64_t batch = CreateRun(json{{"scenario", scenario}, {"mode", "batch"}}.dump());
  EXPECT_EQ(csv_of(batch), live_csv);
  const std::int64_t replay = CreateRun(json{{"replay_of", live}}.dump());
  EXPECT_EQ(csv_of(replay), live_csv);
  EXPECT_EQ(GukRunCsv(scenario.dump()), live_csv);
  // The noise is in the bytes: another sensing seed moves them.
  const std::int64_t other =
      CreateRun(json{{"scenario", NoisyScenario(4)}, {"mode", "batch"}}.dump());
  EXPECT_NE(csv_of(other), live_csv);
}

}  // namespace
}  // namespace guk::apitest
