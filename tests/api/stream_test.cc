// The frame stream of issue 7: the binary layout (f32 and f64 against the JSON frame and the
// stored CSV, bit for bit), late viewers with no gap and no overlap (repeated), a client
// flooding bad commands closed with 1008, and replays exact for every command (one test each).

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

const std::vector<std::string> kFields = {"x",     "y",     "theta", "vx",     "vy",
                                          "omega", "ex",    "ey",    "etheta", "e_norm",
                                          "uce_r", "uce_l", "uci_r", "uci_l"};

template <class T>
T At(const std::string& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));  // the test host is little-endian
  return value;
}

struct Decoded {
  int type = 0, width = 0, region = 0;
  std::uint32_t robots = 0, mask = 0;
  std::int64_t run = 0, index = 0;
  double t = 0;
  std::map<std::string, std::vector<double>> columns;
  double min_robot_distance = 0;  // the trailer: the frame's closest pair
  std::int32_t closest_first = 0, closest_second = 0;
};

Decoded Decode(const std::string& bytes) {
  Decoded d;
  EXPECT_GE(bytes.size(), 40u);
  d.type = static_cast<unsigned char>(bytes[0]);
  d.width = static_cast<unsigned char>(bytes[1]);
  d.region = static_cast<unsigned char>(bytes[2]);
  d.robots = At<std::uint32_t>(bytes, 4);
  d.run = At<std::int64_t>(bytes, 8);
  d.index = At<std::int64_t>(bytes, 16);
  d.t = At<double>(bytes, 24);
  d.mask = At<std::uint32_t>(bytes, 32);
  std::size_t offset = 40;
  for (std::size_t k = 0; k < kFields.size(); ++k) {
    if ((d.mask & (1u << k)) == 0) continue;
    for (std::uint32_t i = 0; i < d.robots; ++i) {
      d.columns[kFields[k]].push_back(d.width == 4 ? At<float>(bytes, offset)
                                                   : At<double>(bytes, offset));
      offset += d.width;
    }
  }
  d.min_robot_distance = At<double>(bytes, offset);
  d.closest_first = At<std::int32_t>(bytes, offset + 8);
  d.closest_second = At<std::int32_t>(bytes, offset + 12);
  EXPECT_EQ(offset + 16, bytes.size()) << "the 16-byte trailer, and nothing after it";
  return d;
}

std::optional<json> FirstOf(WsClient& ws, const std::string& type) {
  for (int k = 0; k < 50; ++k) {
    const auto m = ws.Read(10s);
    if (!m) return std::nullopt;
    if ((*m)["type"] == type) return m;
  }
  return std::nullopt;
}

std::string Url(std::int64_t id) { return "/api/runs/" + std::to_string(id); }
std::string Stream(std::int64_t id, const std::string& query) {
  return Url(id) + "/stream?fps=30" + (query.empty() ? "" : "&" + query);
}

TEST_F(ApiTest, BinaryFramesMatchTheJsonFrameAndTheStoredCsvBitForBit) {
  Start();
  const std::int64_t id = CreateRun(
      json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}, {"speed", 5}}.dump());
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(Post(port(), Url(id) + "/control", R"({"cmd": "pause"})").status, 202);
  // Paused: every viewer's first frame is the frame the run stands at.
  WsClient as_json(port(), Stream(id, ""));
  WsClient as_f64(port(), Stream(
                              id, "encoding=f64&fields=" + [] {
                                std::string all;
                                for (const auto& f : kFields) all += (all.empty() ? "" : ",") + f;
                                return all;
                              }()));
  WsClient as_f32(port(), Stream(id, "encoding=f32"));
  const auto frame = FirstOf(as_json, "frame");
  ASSERT_TRUE(FirstOf(as_f64, "binary"));
  const Decoded f64 = Decode(as_f64.last_binary());
  ASSERT_TRUE(FirstOf(as_f32, "binary"));
  const Decoded f32 = Decode(as_f32.last_binary());
  ASSERT_TRUE(frame);

  EXPECT_EQ(f64.type, 1);
  EXPECT_EQ(f64.width, 8);
  EXPECT_EQ(f32.width, 4);
  EXPECT_EQ(f64.run, id);
  EXPECT_EQ(f64.robots, 2u);
  EXPECT_EQ(f64.index, (*frame)["index"].get<std::int64_t>());
  EXPECT_EQ(f32.index, f64.index);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(f64.t),
            std::bit_cast<std::uint64_t>((*frame)["t"].get<double>()));
  EXPECT_EQ(f64.region, (*frame)["region_active"].get<bool>() ? 1 : 0);
  EXPECT_EQ(f64.mask, (1u << 14) - 1);
  EXPECT_EQ(f32.mask, (1u << 0) | (1u << 1) | (1u << 2) | (1u << 9)) << "x, y, theta, e_norm";
  EXPECT_EQ(f32.columns.size(), 4u);
  // The closest pair, the same in every encoding; of two robots, the distance between them.
  const json& robots = (*frame)["robots"];
  const double apart = std::hypot(robots[1]["x"].get<double>() - robots[0]["x"].get<double>(),
                                  robots[1]["y"].get<double>() - robots[0]["y"].get<double>());
  EXPECT_NEAR((*frame)["min_robot_distance"].get<double>(), apart, 1e-12 * apart);
  EXPECT_EQ((*frame)["closest_robots"], json({0, 1}));
  for (const Decoded* binary : {&f64, &f32}) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(binary->min_robot_distance),
              std::bit_cast<std::uint64_t>((*frame)["min_robot_distance"].get<double>()));
    EXPECT_EQ(binary->closest_first, 0);
    EXPECT_EQ(binary->closest_second, 1);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const json& r = (*frame)["robots"][i];
    for (const char* key : {"x", "y", "theta", "vx", "vy", "omega", "e_norm"}) {
      EXPECT_EQ(f64.columns.at(key)[i], r[key].get<double>()) << key;
    }
    EXPECT_EQ(f64.columns.at("uce_l")[i], r["uce"][1].get<double>());
    EXPECT_EQ(f64.columns.at("uci_r")[i], r["uci"][0].get<double>());
    for (const char* key : {"x", "y", "theta", "e_norm"}) {
      EXPECT_EQ(f32.columns.at(key)[i],
                static_cast<double>(static_cast<float>(r[key].get<double>())))
          << key;
    }
  }

  // The same frame in the stored CSV, every column bit for bit.
  Http(port(), "DELETE", Url(id));
  WaitFinished(id);
  std::istringstream csv(Get(port(), Url(id) + "/samples?format=csv").body);
  std::string line;
  std::getline(csv, line);
  int matched = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 17u);
    if (std::bit_cast<std::uint64_t>(std::stod(cells[0])) != std::bit_cast<std::uint64_t>(f64.t)) {
      continue;
    }
    const std::size_t robot = std::stoul(cells[1]);
    for (std::size_t k = 0; k < kFields.size(); ++k) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(std::strtod(cells[2 + k].c_str(), nullptr)),
                std::bit_cast<std::uint64_t>(f64.columns.at(kFields[k])[robot]))
          << kFields[k] << " of robot " << robot;
    }
    ++matched;
  }
  EXPECT_EQ(matched, 2);

  EXPECT_EQ(WsHandshakeStatus(port(), Stream(id, "encoding=f16")), 400);
  EXPECT_EQ(WsHandshakeStatus(port(), Stream(id, "encoding=f32&fields=x,speed")), 400);
  EXPECT_EQ(WsHandshakeStatus(port(), Stream(id, "fields=x")), 400);
}

// Issue 7 item 3: the history a joining viewer is told to fetch ends exactly at the frame
// before its first live frame. Repeated in one run (and by ctest under load, see README).
TEST_F(ApiTest, LateViewersGetTheHistoryUpToTheirFirstLiveFrameNoGapNoOverlap) {
  Start();
  const std::int64_t id = CreateRun(json{
      {"scenario", json::parse(SmallScenario(100000))},
      {"mode", "live"},
      {"speed", 20}}.dump());
  for (int k = 0; k < 50; ++k) {
    WsClient ws(port(), Stream(id, ""));
    const auto hello = FirstOf(ws, "hello");
    ASSERT_TRUE(hello);
    const auto first = FirstOf(ws, "frame");
    ASSERT_TRUE(first) << "round " << k;
    const long frames = (*hello)["history"]["frames"];
    EXPECT_EQ((*first)["index"].get<long>(), frames) << "round " << k;
    if (frames == 0) continue;
    const json history = Get(port(), (*hello)["history"]["samples_url"].get<std::string>()).json();
    ASSERT_EQ(history["rows"].size(), static_cast<std::size_t>(2 * frames)) << "round " << k;
    const double last_t = history["rows"].back()[0];
    EXPECT_EQ(last_t, (*hello)["history"]["t"].get<double>());
    EXPECT_LT(last_t, (*first)["t"].get<double>());
  }
  Http(port(), "DELETE", Url(id));
}

TEST_F(ApiTest, AClientFloodingBadCommandsIsClosedWith1008AndAReason) {
  Start();
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  WsClient ws(port(), Stream(id, ""));
  ASSERT_TRUE(FirstOf(ws, "hello"));
  for (int k = 0; k < 300 && ws.open(); ++k) ws.Send(R"({"cmd": "fly"})");
  for (int k = 0; k < 1000 && ws.Read(5s);) ++k;
  const auto reason = ws.CloseReason();
  ASSERT_TRUE(reason);
  EXPECT_EQ(reason->first, 1008);
  EXPECT_NE(reason->second.find("too many refused commands"), std::string::npos) << reason->second;
  EXPECT_EQ(Get(port(), "/api/health").json()["status"], "ok");
  EXPECT_EQ(Get(port(), Url(id)).json()["status"], "running");
  Http(port(), "DELETE", Url(id));
}

// Issue 7 item 6: whatever commands a live run took, POST {"replay_of"} computes the same
// frames and stops where it stopped: its CSV equals the original's byte for byte.
// A live run at 20× real time takes `commands`, each sent once the one before has been applied
// (a step: once its frame is there), then runs on for a few frames and is stopped. Its replay, a
// batch run, must end where it did, with the same CSV byte for byte and the same events (t, cmd,
// params): every command replays, whether it shapes the frames (set, stop) or only when they
// came (pause, resume, step, speed: recorded at their t, and nothing else).
class ApiReplayTest : public ApiTest {
 protected:
  long Frames(std::int64_t id) { return Get(port(), Url(id)).json()["live"].value("frames", 0L); }
  void WaitFrames(std::int64_t id, long frames) {
    for (int k = 0; k < 3000 && Frames(id) < frames; ++k) std::this_thread::sleep_for(5ms);
    ASSERT_GE(Frames(id), frames) << "run " << id << " did not reach frame " << frames;
  }
  json Events(std::int64_t id) {
    json out = json::array();
    for (const json& e : Get(port(), Url(id) + "/events").json()) {
      out.push_back({e["t"], e["cmd"], e["params"]});
    }
    return out;
  }

  // Returns the original run's id.
  std::int64_t ExpectExactReplay(const std::vector<std::string>& commands) {
    const std::int64_t id = CreateRun(json{
        {"scenario", json::parse(SmallScenario(1000))},
        {"mode", "live"},
        {"speed", 20}}.dump());
    WaitFrames(id, 10);
    std::vector<std::string> sent;
    for (const std::string& command : commands) {
      const long before = Frames(id);
      const HttpResult r = Post(port(), Url(id) + "/control", command);
      EXPECT_TRUE(r.status == 200 || r.status == 202) << command << ": " << r.body;
      EXPECT_TRUE(r.json().contains("t")) << "applied, not held: " << r.body;
      sent.push_back(json::parse(command)["cmd"]);
      if (sent.back() == "step") WaitFrames(id, before + 1);
      if (sent.back() == "pause") {
        const long at = Frames(id);
        std::this_thread::sleep_for(200ms);  // a pause that lasts: time stands still meanwhile
        EXPECT_EQ(Frames(id), at) << "a paused run computes no frame";
      }
    }
    WaitFrames(id, Frames(id) + 5);
    EXPECT_EQ(Post(port(), Url(id) + "/control", R"({"cmd": "stop"})").status, 202);
    const json original = WaitFinished(id);
    EXPECT_EQ(original["status"], "cancelled");
    const json events = Events(id);
    sent.push_back("stop");
    EXPECT_EQ(events.size(), sent.size()) << events.dump();
    for (std::size_t k = 0; k < std::min(events.size(), sent.size()); ++k) {
      EXPECT_EQ(events[k][1], sent[k]) << events.dump();
    }

    const std::int64_t replay = CreateRun(json{{"replay_of", id}}.dump());
    const json again = WaitFinished(replay);
    EXPECT_EQ(again["mode"], "batch");
    EXPECT_EQ(again["status"], "cancelled") << "the replay stops where the run did";
    EXPECT_EQ(again["summary"]["frames"], original["summary"]["frames"]);
    EXPECT_LT(original["summary"]["frames"].get<long>(), 10001);
    EXPECT_EQ(Get(port(), Url(replay) + "/samples?format=csv").body,
              Get(port(), Url(id) + "/samples?format=csv").body);
    EXPECT_EQ(Events(replay), events) << "every event replays at its t";
    return id;
  }
};

TEST_F(ApiReplayTest, AReplayOfAStopIsExact) {
  Start();
  ExpectExactReplay({});
}

TEST_F(ApiReplayTest, AReplayOfAPauseAndAResumeIsExact) {
  Start();
  ExpectExactReplay({R"({"cmd": "pause"})", R"({"cmd": "resume"})"});
}

TEST_F(ApiReplayTest, AReplayOfStepsWhilePausedIsExact) {
  Start();
  const std::int64_t id = ExpectExactReplay(
      {R"({"cmd": "pause"})", R"({"cmd": "step"})", R"({"cmd": "step"})", R"({"cmd": "resume"})"});
  // Each step is stored at the frame it advanced from: pause and the first step at one t.
  const json events = Events(id);
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(events[1][0], events[0][0]);
  EXPECT_NEAR(events[2][0].get<double>(), events[1][0].get<double>() + 0.1, 1e-9);
  EXPECT_NEAR(events[3][0].get<double>(), events[2][0].get<double>() + 0.1, 1e-9);
}

TEST_F(ApiReplayTest, AReplayOfASpeedChangeIsExact) {
  Start();
  ExpectExactReplay({R"({"cmd": "speed", "value": 7})"});
}

TEST_F(ApiReplayTest, AReplayOfASetIsExactAndTheSetChangedTheFrames) {
  Start();
  const std::int64_t id = ExpectExactReplay({R"({"cmd": "set", "alpha": 6, "beta": 2})"});
  // The set mattered: the batch run without it differs from the set's t on.
  const std::int64_t plain = CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}}.dump());
  WaitFinished(plain);
  const double t_set = Events(id)[0][0];
  const json with = Get(port(), Url(id) + "/samples?format=json").json()["rows"];
  const json without =
      Get(port(), Url(plain) + "/samples?format=json&to=" + std::to_string(t_set + 1))
          .json()["rows"];
  // The set comes at frame 10 or later (when the first frames reach the store): rows before it
  // and a second of rows after it.
  const auto after = std::count_if(without.begin(), without.end(),
                                   [&](const json& row) { return row[0] > t_set + 1e-9; });
  ASSERT_GE(after, 5) << "t_set = " << t_set << ", " << without.size() << " rows";
  ASSERT_GE(without.size() - after, 10u) << "t_set = " << t_set;
  bool differs = false;
  for (std::size_t k = 0; k < without.size() && k < with.size(); ++k) {
    const double t = with[k][0];
    if (t <= t_set + 1e-9) {
      EXPECT_EQ(with[k], without[k]) << "t = " << t;
    }
    differs = differs || with[k] != without[k];
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace guk::apitest
