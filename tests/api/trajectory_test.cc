// POST /api/scenarios/trajectory: q₀ʳ(t) and hᵢ(t) evaluated by the engine for a time window,
// which the page draws (leader path, formation targets) instead of evaluating expressions itself.

#include <cmath>
#include <numbers>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

// A figure-eight leader over 20 000 s (the case the page used to draw as a bow-tie) with a
// param, a let and a ternary in the formation, so the answer must come from the real compiler.
json FigureEight() {
  return json::parse(R"json({
    "version": 1, "name": "eight",
    "robots": {"initial": [{"x": 0, "y": 0}, {"x": 1, "y": 1}, {"x": -1, "y": 1}]},
    "topology": {"leader": [{"to": 1, "weight": 1}], "edges": [{"from": 1, "to": 2, "weight": 1}]},
    "leader": {"q": ["10*sin(2*pi*t/200)", "5*sin(4*pi*t/200)", "0"]},
    "formation": {"params": {"w": 0.5}, "let": {"R": "t < 100 ? 2 : 3"},
                  "h": [["R*cos(w*t)", "R*sin(w*t)", "0"], ["-R", "0", "w*t"]]},
    "gains": {"alpha": 2, "beta": 1},
    "sim": {"t_end": 20000, "dt_out": 0.1}
  })json");
}

TEST_F(ApiTest, TrajectoryEvaluatesTheLeaderPathAndOffsetsExactly) {
  Start();
  const HttpResult r =
      Post(port(), "/api/scenarios/trajectory",
           json{{"scenario", FigureEight()}, {"from", 50}, {"to", 150}, {"samples", 5}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const json out = r.json();
  EXPECT_EQ(out["t"], json::array({50.0, 75.0, 100.0, 125.0, 150.0}));
  EXPECT_EQ(out["leader_mode"], "reference");
  EXPECT_EQ(out["followers"], 2);
  EXPECT_EQ(out["edges"], json::parse("[[1, 2], [0, 1]]")) << "edges, then the leader's links";
  ASSERT_EQ(out["leader"].size(), 5u);
  ASSERT_EQ(out["h"].size(), 5u);
  const double pi = std::numbers::pi;
  for (std::size_t k = 0; k < 5; ++k) {
    const double t = out["t"][k];
    const json& q = out["leader"][k];
    EXPECT_NEAR(q[0].get<double>(), 10 * std::sin(2 * pi * t / 200), 1e-12) << "t = " << t;
    EXPECT_NEAR(q[1].get<double>(), 5 * std::sin(4 * pi * t / 200), 1e-12) << "t = " << t;
    EXPECT_EQ(q[2].get<double>(), 0.0);
    const double radius = t < 100 ? 2 : 3;  // the let's ternary switches at t = 100
    const json& h = out["h"][k];
    ASSERT_EQ(h.size(), 6u);
    EXPECT_NEAR(h[0].get<double>(), radius * std::cos(0.5 * t), 1e-12) << "t = " << t;
    EXPECT_NEAR(h[1].get<double>(), radius * std::sin(0.5 * t), 1e-12);
    EXPECT_NEAR(h[3].get<double>(), -radius, 1e-12);
    EXPECT_NEAR(h[5].get<double>(), 0.5 * t, 1e-12);
  }
}

TEST_F(ApiTest, TrajectoryDefaultsToTheWholeRunAndAPresetByName) {
  Start();
  const json whole =
      Post(port(), "/api/scenarios/trajectory", json{{"scenario", FigureEight()}}.dump()).json();
  ASSERT_EQ(whole["t"].size(), 1001u) << whole.dump().substr(0, 300);
  EXPECT_EQ(whole["t"].front(), 0.0);
  EXPECT_EQ(whole["t"].back(), 20000.0) << "the last sample is t_end itself";

  const HttpResult preset =
      Post(port(), "/api/scenarios/trajectory",
           json{{"preset", "paper-fig6"}, {"samples", 3}, {"formation", false}}.dump());
  ASSERT_EQ(preset.status, 200) << preset.body;
  EXPECT_TRUE(preset.json()["h"].is_null());
  EXPECT_EQ(preset.json()["leader"].size(), 3u);
}

TEST_F(ApiTest, TrajectoryGivesTheInitialPosesAGeneratorPlacedWhenAsked) {
  Start();
  const json generated = json::parse(R"({
    "version": 1, "name": "generated",
    "robots": {"initial": {"leader": {"x": 1, "y": -2, "theta": 0.5},
                           "generator": {"kind": "circle", "followers": 5, "radius": 3, "phase": 0.2}}},
    "topology": {"generator": {"kind": "ring", "leader": [1]}},
    "formation": {"h": {"generator": {"kind": "circle", "radius": 3}}},
    "gains": {"alpha": 2, "beta": 1},
    "sim": {"t_end": 1}
  })");
  const HttpResult asked =
      Post(port(), "/api/scenarios/trajectory",
           json{{"scenario", generated}, {"samples", 2}, {"initial", true}}.dump());
  ASSERT_EQ(asked.status, 200) << asked.body;
  const json initial = asked.json()["initial"];
  ASSERT_EQ(initial.size(), 6u) << initial.dump();
  EXPECT_EQ(initial[0], json::array({1.0, -2.0, 0.5}));
  // The circle generator around the origin: x = R sin φᵢ, y = R cos φᵢ, φᵢ = phase + 2π(i−1)/n.
  for (int i = 1; i <= 5; ++i) {
    const double angle = 0.2 + 2 * std::numbers::pi * (i - 1) / 5;
    EXPECT_NEAR(initial[i][0].get<double>(), 3 * std::sin(angle), 1e-12) << "robot " << i;
    EXPECT_NEAR(initial[i][1].get<double>(), 3 * std::cos(angle), 1e-12) << "robot " << i;
  }
  const json unasked = Post(port(), "/api/scenarios/trajectory",
                            json{{"scenario", generated}, {"samples", 2}}.dump())
                           .json();
  EXPECT_FALSE(unasked.contains("initial")) << "the answer is unchanged unless asked";
}

TEST_F(ApiTest, TrajectoryOfANetworkLeaderHasNoPath) {
  Start();
  json doc = FigureEight();
  doc.erase("leader");
  const json out =
      Post(port(), "/api/scenarios/trajectory", json{{"scenario", doc}, {"samples", 2}}.dump())
          .json();
  EXPECT_EQ(out["leader_mode"], "network");
  EXPECT_TRUE(out["leader"].is_null());
  EXPECT_EQ(out["h"].size(), 2u);
}

TEST_F(ApiTest, TrajectoryRejectsBadWindowsAndScenariosAtTheirField) {
  Start();
  const auto error = [&](const json& body) {
    const HttpResult r = Post(port(), "/api/scenarios/trajectory", body.dump());
    EXPECT_EQ(r.status, 400) << r.body;
    return r.json()["error"];
  };
  json e = error({{"scenario", FigureEight()}, {"from", 10}, {"to", 5}});
  EXPECT_EQ(e["path"], "/to");
  EXPECT_EQ(e["message"], "must not be before from (10), got 5");
  e = error({{"scenario", FigureEight()}, {"samples", 0}});
  EXPECT_EQ(e["path"], "/samples");
  EXPECT_EQ(e["message"], "must be an integer from 1 to 20001, got number 0");
  e = error({{"scenario", FigureEight()}, {"from", "soon"}});
  EXPECT_EQ(e["path"], "/from");
  json bad = FigureEight();
  bad["leader"]["q"][0] = "10*sin(";
  e = error({{"scenario", bad}});
  EXPECT_EQ(e["code"], "invalid_scenario");
  EXPECT_EQ(e["path"], "/scenario/leader/q/0");
  EXPECT_EQ(Http(port(), "GET", "/api/scenarios/trajectory").status, 405);
}

TEST_F(ApiTest, TrajectoryTracesTheBoundsOfAConstraintThatIsARegionInThePlane) {
  Start();
  // circle-arena: g = hypot(x − 10, y) below 16 (outer), acting past 15.5 (inner).
  const HttpResult r = Post(port(), "/api/scenarios/trajectory",
                            json::parse(R"({
    "preset": "circle-arena", "samples": 1, "formation": false,
    "level_sets": {"t": 0, "x": [-10, 30], "y": [-20, 20], "n": 161}})")
                                .dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const json sets = r.json()["level_sets"];
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0]["name"], "arena");
  EXPECT_EQ(sets[0]["constraint"], 0);
  ASSERT_EQ(sets[0]["curves"].size(), 2u);
  for (const json& curve : sets[0]["curves"]) {
    const double radius = curve["bound"] == "outer" ? 16 : 15.5;
    EXPECT_EQ(curve["level"].get<double>(), radius);
    ASSERT_GT(curve["segments"].size(), 100u);
    for (const json& s : curve["segments"]) {
      EXPECT_NEAR(std::hypot(s[0].get<double>() - 10, s[1].get<double>()), radius, 1e-3);
      EXPECT_NEAR(std::hypot(s[2].get<double>() - 10, s[3].get<double>()), radius, 1e-3);
    }
  }
  // Without the key the answer has none.
  const HttpResult plain =
      Post(port(), "/api/scenarios/trajectory", R"({"preset": "circle-arena", "samples": 1})");
  EXPECT_FALSE(plain.json().contains("level_sets"));

  const auto error = [&](const json& level_sets) {
    const HttpResult bad =
        Post(port(), "/api/scenarios/trajectory",
             json{{"preset", "circle-arena"}, {"samples", 1}, {"level_sets", level_sets}}.dump());
    EXPECT_EQ(bad.status, 400) << bad.body;
    return bad.json()["error"];
  };
  json e = error({{"t", 0}, {"x", {5, 1}}, {"y", {0, 1}}});
  EXPECT_EQ(e["path"], "/level_sets/x");
  EXPECT_EQ(e["message"], "must be [low, high] with low < high, got [5,1]");
  e = error({{"t", 0}, {"x", {0, 1}}, {"y", {0, 1}}, {"n", 1000}});
  EXPECT_EQ(e["path"], "/level_sets/n");
  EXPECT_EQ(e["message"], "must be an integer from 2 to 501, got 1000");
  e = error({{"x", {0, 1}}, {"y", {0, 1}}});
  EXPECT_EQ(e["path"], "/level_sets/t");
  e = error({{"t", 0}, {"x", {0, 1}}, {"y", {0, 1}}, {"grid", 3}});
  EXPECT_EQ(e["path"], "/level_sets/grid");
}

// Every number of the answer is finite or the answer is an error that says where: a window
// from -1e308 used to overflow the sample times into nulls.
TEST_F(ApiTest, TrajectoryRefusesWhatItCannotSampleInsteadOfAnsweringNulls) {
  Start();
  const auto post = [&](const json& extra) {
    json body = {{"scenario", FigureEight()}};
    body.update(extra);
    return Post(port(), "/api/scenarios/trajectory", body.dump());
  };
  const HttpResult wide = post({{"from", -1e308}});
  EXPECT_EQ(wide.status, 400) << wide.body;
  EXPECT_EQ(wide.json()["error"]["path"], "/from");
  EXPECT_EQ(wide.json()["error"]["message"],
            "the window from -1e+308 to 20000 s is too wide to sample in double precision");
  const HttpResult far = post({{"from", -1e300}, {"to", 1e300}, {"samples", 3}});
  ASSERT_EQ(far.status, 200) << far.body;
  EXPECT_EQ(far.json()["t"], json::array({-1e300, 0.0, 1e300}));

  json growing = FigureEight();
  growing["formation"]["h"][1][2] = "exp(t)";
  const HttpResult overflow =
      Post(port(), "/api/scenarios/trajectory",
           json{{"scenario", growing}, {"from", 0}, {"to", 1000}, {"samples", 11}}.dump());
  EXPECT_EQ(overflow.status, 422) << overflow.body;
  EXPECT_EQ(overflow.json()["error"]["code"], "not_finite");
  EXPECT_EQ(overflow.json()["error"]["path"], "/scenario/formation/h/1/2");
  EXPECT_EQ(overflow.json()["error"]["message"], "has no finite value at t = 800");
}

}  // namespace
}  // namespace guk::apitest
