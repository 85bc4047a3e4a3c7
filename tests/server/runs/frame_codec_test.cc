// A frame stored and read back writes the same CSV rows; the frame message is JSON.

#include "server/runs/frame_codec.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/scenario/samples_csv.h"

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
  frame.min_robot_distance = 0.30000000000000004;
  frame.closest_first = 0;
  frame.closest_second = 2;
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
  EXPECT_EQ(message["min_robot_distance"].get<double>(), frame.min_robot_distance);
  EXPECT_EQ(message["closest_robots"], nlohmann::json({0, 2}));
  for (const char* key : {"x", "y", "theta", "vx", "vy", "omega", "e_norm", "uce", "uci"}) {
    EXPECT_TRUE(r0.contains(key)) << key;
  }
}

TEST(FrameCodec, AFrameWithConstraintsNamesTheActiveOnesAndOneWithoutHasNoKey) {
  Frame frame = SomeFrame();
  const std::string without = FrameMessage(frame, {"arena", "rock \"big\""});
  EXPECT_EQ(without, FrameMessage(frame));
  EXPECT_FALSE(nlohmann::json::parse(without).contains("constraints_active"));
  frame.constraints = {{true, 0.25}, {false, 3.0}, {true, 1e-9}};
  const std::vector<std::string> names = {"arena", "rock", "bar \"b\""};
  const auto message = nlohmann::json::parse(FrameMessage(frame, names));
  EXPECT_EQ(message["constraints_active"], nlohmann::json({"arena", "bar \"b\""}));
  frame.constraints = {{false, 0.25}, {false, 3.0}, {false, 1e-9}};
  EXPECT_EQ(nlohmann::json::parse(FrameMessage(frame, names))["constraints_active"],
            nlohmann::json::array());
  // The JSON encoding carries them; the binary ones keep their layout.
  EXPECT_EQ(EncodeFrame(frame, 1, StreamFormat{}, names), FrameMessage(frame, names));
}

TEST(FrameCodec, TheJsonFrameIsTheDesignShapeByteForByte) {
  Frame frame;
  frame.index = 3;
  frame.t = 0.30000000000000004;
  frame.robots.resize(1);
  RobotSample& r = frame.robots[0];
  r.x = 1, r.y = 2, r.theta = 3, r.vx = 4, r.vy = 5, r.omega = 6, r.ex = 7, r.ey = 8;
  r.etheta = 9, r.e_norm = 10, r.uce_r = 11, r.uce_l = 12, r.uci_r = 13, r.uci_l = 14;
  frame.e_norm_total = 10;
  // A single robot: no closest pair.
  EXPECT_EQ(FrameMessage(frame),
            R"({"type":"frame","index":3,"t":0.30000000000000004,"region_active":false,)"
            R"("e_norm_total":10,"min_robot_distance":null,"closest_robots":null,)"
            R"("robots":[{"x":1,"y":2,"theta":3,"vx":4,"vy":5,"omega":6,)"
            R"("e_norm":10,"uce":[11,12],"uci":[13,14]}]})");
}

TEST(FrameCodec, TheBinaryFrameHasTheDocumentedLayout) {
  Frame frame = SomeFrame();
  frame.robots[1].y = 1e300;  // beyond float: +inf in f32
  StreamFormat format;
  format.encoding = StreamEncoding::kF32;
  format.fields = (1u << 1) | (1u << 13);  // y, uci_l
  const std::string bytes = BinaryFrameMessage(frame, 42, format);
  ASSERT_EQ(bytes.size(), kBinaryFrameHeader + 2 * 3 * 4 + kBinaryFrameTrailer);
  const auto at = [&bytes](std::size_t offset, auto value) {
    std::memcpy(&value, bytes.data() + offset, sizeof value);
    return value;
  };
  EXPECT_EQ(bytes[0], 1);
  EXPECT_EQ(bytes[1], 4);
  EXPECT_EQ(bytes[2], 1);  // region_active
  EXPECT_EQ(at(4, std::uint32_t{}), 3u);
  EXPECT_EQ(at(8, std::int64_t{}), 42);
  EXPECT_EQ(at(16, std::int64_t{}), 7);
  EXPECT_EQ(at(24, double{}), frame.t);
  EXPECT_EQ(at(32, std::uint32_t{}), format.fields);
  EXPECT_EQ(at(40, float{}), static_cast<float>(frame.robots[0].y));
  EXPECT_EQ(at(44, float{}), std::numeric_limits<float>::infinity());
  EXPECT_EQ(at(52, float{}), static_cast<float>(frame.robots[0].uci_l));
  // The trailer: the closest pair, its distance a double in either encoding.
  EXPECT_EQ(at(64, double{}), frame.min_robot_distance);
  EXPECT_EQ(at(72, std::int32_t{}), 0);
  EXPECT_EQ(at(76, std::int32_t{}), 2);
  format.encoding = StreamEncoding::kF64;
  const std::string wide = BinaryFrameMessage(frame, 42, format);
  EXPECT_EQ(wide.size(), kBinaryFrameHeader + 2 * 3 * 8 + kBinaryFrameTrailer);
  double ey = 0;
  std::memcpy(&ey, wide.data() + 40 + 8, 8);
  EXPECT_EQ(ey, 1e300);
}

TEST(FrameCodec, StreamFormatsAreParsedWithWhereTheyAreWrong) {
  const auto parse = [](std::map<std::string, std::string> query) {
    return ParseStreamFormat(query);
  };
  EXPECT_EQ(std::get<StreamFormat>(parse({})).encoding, StreamEncoding::kJson);
  const auto f32 = std::get<StreamFormat>(parse({{"encoding", "f32"}}));
  EXPECT_EQ(f32.fields, (1u << 0) | (1u << 1) | (1u << 2) | (1u << 9));
  const auto chosen = std::get<StreamFormat>(parse({{"encoding", "f64"}, {"fields", "uce_r,x"}}));
  EXPECT_EQ(chosen.fields, (1u << 10) | 1u);
  const auto bad = std::get<StreamFormatError>(parse({{"encoding", "f32"}, {"fields", "x,,y"}}));
  EXPECT_EQ(bad.path, "?fields");
  EXPECT_NE(bad.message.find("valid: x, y, theta"), std::string::npos) << bad.message;
  EXPECT_EQ(std::get<StreamFormatError>(parse({{"encoding", "bf16"}})).path, "?encoding");
  EXPECT_EQ(std::get<StreamFormatError>(parse({{"fields", "x"}})).path, "?fields");
}

}  // namespace
}  // namespace guk::runs
