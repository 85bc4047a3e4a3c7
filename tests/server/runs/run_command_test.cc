// The commands of a live run: what is accepted, and where the error points when not.

#include "server/runs/run_command.h"

#include <gtest/gtest.h>

namespace guk::runs {
namespace {

using nlohmann::json;

CommandError ErrorOf(const json& command) {
  auto parsed = ParseCommand(command);
  EXPECT_TRUE(std::holds_alternative<CommandError>(parsed)) << command.dump();
  return std::holds_alternative<CommandError>(parsed) ? std::get<CommandError>(parsed)
                                                      : CommandError{};
}

RunCommand CommandOf(const json& command) {
  auto parsed = ParseCommand(command);
  if (auto* error = std::get_if<CommandError>(&parsed)) {
    ADD_FAILURE() << command.dump() << ": " << error->path << ": " << error->message;
    return {};
  }
  return std::get<RunCommand>(parsed);
}

TEST(RunCommand, TheSimpleCommands) {
  EXPECT_EQ(CommandOf({{"cmd", "pause"}}).kind, CommandKind::kPause);
  EXPECT_EQ(CommandOf({{"cmd", "resume"}}).kind, CommandKind::kResume);
  EXPECT_EQ(CommandOf({{"cmd", "step"}}).kind, CommandKind::kStep);
  EXPECT_EQ(CommandOf({{"cmd", "stop"}}).kind, CommandKind::kStop);
  const RunCommand speed = CommandOf({{"cmd", "speed"}, {"value", 2.5}});
  EXPECT_EQ(speed.kind, CommandKind::kSpeed);
  EXPECT_EQ(speed.speed, 2.5);
  EXPECT_EQ(speed.params, json({{"value", 2.5}}));
}

TEST(RunCommand, ErrorsNameThePath) {
  EXPECT_EQ(ErrorOf(json::array()).path, "");
  EXPECT_EQ(ErrorOf({{"command", "pause"}}).path, "/cmd");
  const CommandError unknown = ErrorOf({{"cmd", "fly"}});
  EXPECT_EQ(unknown.path, "/cmd");
  EXPECT_EQ(unknown.code, "invalid_command");
  EXPECT_NE(unknown.message.find("pause, resume, step, speed, set, stop"), std::string::npos);
  EXPECT_EQ(ErrorOf({{"cmd", "speed"}}).path, "/value");
  EXPECT_EQ(ErrorOf({{"cmd", "speed"}, {"value", 0}}).path, "/value");
  EXPECT_EQ(ErrorOf({{"cmd", "speed"}, {"value", 1e6}}).path, "/value");
  EXPECT_EQ(ErrorOf({{"cmd", "speed"}, {"value", "2"}}).path, "/value");
  EXPECT_EQ(ErrorOf({{"cmd", "pause"}, {"now", true}}).path, "/now");
}

TEST(RunCommand, SetTakesGainsAndARegion) {
  const RunCommand set = CommandOf({{"cmd", "set"}, {"alpha", 3}, {"gamma2", 0.5}});
  EXPECT_EQ(set.kind, CommandKind::kSet);
  Controls controls;
  controls.gains = {1, 1, 1, 1};
  const Controls next = ApplySet(controls, set);
  EXPECT_EQ(next.gains.alpha, 3);
  EXPECT_EQ(next.gains.beta, 1);
  EXPECT_EQ(next.gains.gamma2, 0.5);
  EXPECT_FALSE(next.region);

  const json region = {{"outer", {{"x", {-10, 10}}, {"y", {-5, 5}}}},
                       {"inner", {{"x", {-9, 9}}, {"y", {-4, 4}}}}};
  const RunCommand with_region = CommandOf({{"cmd", "set"}, {"region", region}});
  ASSERT_TRUE(with_region.region);
  EXPECT_TRUE(with_region.region->enforce);
  EXPECT_EQ(with_region.region->outer.x_hi, 10);
  EXPECT_TRUE(ApplySet(controls, with_region).region_enforced());

  const RunCommand wrapped = CommandOf({{"cmd", "set"}, {"params", {{"beta", 4}}}});
  EXPECT_EQ(wrapped.beta, 4);
  EXPECT_EQ(wrapped.params, json({{"beta", 4}}));
  EXPECT_EQ(ErrorOf({{"cmd", "set"}, {"beta", 1}, {"params", {{"beta", 4}}}}).path, "/params/beta");
  EXPECT_EQ(ErrorOf({{"cmd", "set"}}).path, "");
  EXPECT_EQ(ErrorOf({{"cmd", "set"}, {"alpha", -1}}).path, "/alpha");
  EXPECT_EQ(ErrorOf({{"cmd", "set"}, {"delta", 1}}).path, "/delta");
  json bad_region = region;
  bad_region["inner"]["x"] = {-11, 9};
  EXPECT_EQ(ErrorOf({{"cmd", "set"}, {"region", bad_region}}).path, "/region/inner/x");
  bad_region = region;
  bad_region.erase("outer");
  EXPECT_EQ(ErrorOf({{"cmd", "set"}, {"region", bad_region}}).path, "/region/outer");
}

TEST(RunCommand, AViewersTextIsJsonWithTheDepthLimitThenACommand) {
  const auto taken = ParseCommandText(R"({"cmd": "speed", "value": 4})", 64);
  ASSERT_TRUE(std::holds_alternative<RunCommand>(taken));
  EXPECT_EQ(std::get<RunCommand>(taken).speed, 4);
  const auto not_json = ParseCommandText("{\"cmd\": \n pause}", 64);
  ASSERT_TRUE(std::holds_alternative<CommandError>(not_json));
  EXPECT_EQ(std::get<CommandError>(not_json).code, "invalid_json");
  EXPECT_NE(std::get<CommandError>(not_json).message.find("line 2, column"), std::string::npos)
      << std::get<CommandError>(not_json).message;
  const auto deep = ParseCommandText(std::string(5, '[') + std::string(5, ']'), 4);
  ASSERT_TRUE(std::holds_alternative<CommandError>(deep));
  EXPECT_EQ(std::get<CommandError>(deep).code, "invalid_json");
  EXPECT_NE(std::get<CommandError>(deep).message.find("deeper than 4"), std::string::npos)
      << std::get<CommandError>(deep).message;
  const auto unknown = ParseCommandText(R"({"cmd": "warp"})", 64);
  ASSERT_TRUE(std::holds_alternative<CommandError>(unknown));
  EXPECT_EQ(std::get<CommandError>(unknown).code, "invalid_command");
  EXPECT_EQ(std::get<CommandError>(unknown).path, "/cmd");
}

}  // namespace
}  // namespace guk::runs
