// A frame stored and read back writes the same CSV rows; the frame message is JSON.

#include "server/runs/frame_codec.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/samples_csv.h"

namespace guk::runs {
namespace {

Frame SomeFrame() {
  Frame frame;
  frame.index = 7;
  frame.t = 0.7000000000000001;
  frame.region_active = true;
  frame.robots.resize(3);
  double v = 0.1;
  for (RobotSample& r : frame.robots) {
    for (double* field : {&r.x, &r.y, &r.theta, &r.vx, &r.vy, &r.omega, &r.ex, &r.ey, &r.etheta,
                          &r.e_norm, &r.uce_r, &r.uce_l, &r.uci_r, &r.uci_l}) {
      *field = v;
      v = v * -1.37 + 1e-17;
    }
  }
  frame.robots[2].uci_l = -0.0;
  frame.robots[2].ey = 5e-324;  // subnormal
  for (const RobotSample& r : frame.robots) frame.e_norm_total += r.e_norm;
  return frame;
}

TEST(FrameCodec, AStoredFrameGivesTheSameCsvRows) {
  const Frame frame = SomeFrame();
  const storage::FrameRow row = ToFrameRow(frame);
  EXPECT_EQ(row.values.size(), 3u * storage::kValuesPerRobot);
  const Frame back = FromFrameRow(row);
  std::string a, b;
  AppendFrameRows(frame, a);
  AppendFrameRows(back, b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(back.index, 7);
  EXPECT_TRUE(back.region_active);
  EXPECT_EQ(back.e_norm_total, frame.e_norm_total);
}

TEST(FrameCodec, TheFrameMessageHasTheDesignShape) {
  Frame frame = SomeFrame();
  frame.robots[1].x = std::numeric_limits<double>::quiet_NaN();
  const auto message = nlohmann::json::parse(FrameMessage(frame));
  EXPECT_EQ(message["type"], "frame");
  EXPECT_EQ(message["t"].get<double>(), frame.t);
  EXPECT_EQ(message["region_active"], true);
  ASSERT_EQ(message["robots"].size(), 3u);
  const auto& r0 = message["robots"][0];
  EXPECT_EQ(r0["x"].get<double>(), frame.robots[0].x);
  EXPECT_EQ(r0["uce"], nlohmann::json({frame.robots[0].uce_r, frame.robots[0].uce_l}));
  EXPECT_EQ(r0["uci"], nlohmann::json({frame.robots[0].uci_r, frame.robots[0].uci_l}));
  EXPECT_TRUE(message["robots"][1]["x"].is_null()) << "NaN is written as null";
  for (const char* key : {"x", "y", "theta", "vx", "vy", "omega", "e_norm", "uce", "uci"}) {
    EXPECT_TRUE(r0.contains(key)) << key;
  }
}

}  // namespace
}  // namespace guk::runs
