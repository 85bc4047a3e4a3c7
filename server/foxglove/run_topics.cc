#include "server/foxglove/run_topics.h"

#include <algorithm>
#include <cmath>

#include "engine/model.h"
#include "server/runs/frame_codec.h"

namespace guk::foxglove {

extern const std::string_view kSceneUpdateSchema;       // foxglove_schemas.cc, generated
extern const std::string_view kFrameTransformsSchema;   // from server/foxglove/schemas/
extern const std::string_view kFormationMetricsSchema;  // by embed_schemas.cmake

namespace {

using runs::AppendJsonNumber;

// Sizes in metres of what the scene draws.
constexpr double kArrowLength = 0.4;
constexpr double kLineThickness = 0.03;

void AppendTime(std::string& out, std::uint64_t ns) {
  out += R"({"sec":)";
  out += std::to_string(ns / 1'000'000'000);
  out += R"(,"nsec":)";
  out += std::to_string(ns % 1'000'000'000);
  out += '}';
}

void AppendColor(std::string& out, double r, double g, double b, double a) {
  out += R"({"r":)";
  AppendJsonNumber(out, r);
  out += R"(,"g":)";
  AppendJsonNumber(out, g);
  out += R"(,"b":)";
  AppendJsonNumber(out, b);
  out += R"(,"a":)";
  AppendJsonNumber(out, a);
  out += '}';
}

// A pose at (x, y, 0) turned by θ about z: the quaternion (0, 0, sin θ/2, cos θ/2).
void AppendPose(std::string& out, double x, double y, double theta) {
  out += R"({"position":{"x":)";
  AppendJsonNumber(out, x);
  out += R"(,"y":)";
  AppendJsonNumber(out, y);
  out += R"(,"z":0},"orientation":{"x":0,"y":0,"z":)";
  AppendJsonNumber(out, std::sin(theta / 2));
  out += R"(,"w":)";
  AppendJsonNumber(out, std::cos(theta / 2));
  out += "}}";
}

// A SceneEntity in "world" that stays until replaced, with `primitives` (a JSON fragment that
// sets "arrows" or "lines") and every other primitive list empty.
void AppendEntity(std::string& out, std::uint64_t ns, std::string_view id, bool arrows,
                  const std::string& primitives) {
  out += R"({"timestamp":)";
  AppendTime(out, ns);
  out += R"(,"frame_id":"world","id":")";
  out += id;
  out += R"(","lifetime":{"sec":0,"nsec":0},"frame_locked":false,"metadata":[],"arrows":)";
  out += arrows ? primitives : "[]";
  out += R"(,"cubes":[],"spheres":[],"cylinders":[],"lines":)";
  out += arrows ? "[]" : primitives;
  out += R"(,"triangles":[],"texts":[],"models":[]})";
}

// A LinePrimitive through `points` in "world": type 0 a strip, 1 a loop, 2 a list (pairs).
void AppendLine(std::string& out, int type, const std::vector<std::array<double, 2>>& points,
                double r, double g, double b) {
  out += R"({"type":)";
  out += std::to_string(type);
  out += R"(,"pose":)";
  AppendPose(out, 0, 0, 0);
  out += R"(,"thickness":)";
  AppendJsonNumber(out, kLineThickness);
  out += R"(,"scale_invariant":false,"points":[)";
  for (std::size_t k = 0; k < points.size(); ++k) {
    out += k > 0 ? R"(,{"x":)" : R"({"x":)";
    AppendJsonNumber(out, points[k][0]);
    out += R"(,"y":)";
    AppendJsonNumber(out, points[k][1]);
    out += R"(,"z":0})";
  }
  out += R"(],"color":)";
  AppendColor(out, r, g, b, 1);
  out += R"(,"colors":[],"indices":[]})";
}

// Points per side of the grid the constraints' level sets are traced on.
constexpr int kLevelSetGrid = 121;

std::vector<std::array<double, 2>> Corners(const Box& box) {
  return {{box.x_lo, box.y_lo}, {box.x_hi, box.y_lo}, {box.x_hi, box.y_hi}, {box.x_lo, box.y_hi}};
}

// One per-robot field of the frame as a JSON array.
void AppendColumn(std::string& out, std::string_view key, const Frame& frame,
                  double RobotSample::*member) {
  out += ",\"";
  out += key;
  out += "\":[";
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    if (i > 0) out += ',';
    AppendJsonNumber(out, frame.robots[i].*member);
  }
  out += ']';
}

}  // namespace

TopicInfo Topic(std::string_view run, TopicKind kind) {
  const std::string base = "/run/" + std::string(run);
  switch (kind) {
    case TopicKind::kScene:
      return {base + "/scene", "foxglove.SceneUpdate", kSceneUpdateSchema};
    case TopicKind::kTransforms:
      return {base + "/transforms", "foxglove.FrameTransforms", kFrameTransformsSchema};
    case TopicKind::kMetrics:
      return {base + "/metrics", "guk.FormationMetrics", kFormationMetricsSchema};
    case TopicKind::kLeaderPath:
      return {base + "/leader_path", "foxglove.SceneUpdate", kSceneUpdateSchema};
  }
  throw std::logic_error("Topic: an unknown kind");
}

std::uint64_t TimeNanoseconds(double t) {
  if (!(t > 0)) return 0;  // frames start at t = 0
  return static_cast<std::uint64_t>(std::llround(t * 1e9));
}

RunTopics::RunTopics(std::string run, const Scenario& scenario)
    : run_(std::move(run)), region_(scenario.region) {
  for (const ConstraintConfig& c : scenario.constraints) {
    if (IsPlaneRegion(scenario, c)) constrained_ = scenario;
  }
  const Model model = BuildModel(scenario);
  if (!model.references.has_leader_path()) {
    if (constrained_) SetConstraintGrid(scenario);
    return;
  }
  // q₀ʳ at kLeaderPathPoints times over [0, t_end], the last one t_end itself.
  References::Scratch scratch;
  model.references.PrepareScratch(scratch);
  const std::size_t entries = 3 * static_cast<std::size_t>(scenario.followers());
  std::vector<double> h(entries), h_dot(entries), h_ddot(entries);
  Jet leader[3];
  const double t_end = scenario.sim.t_end;
  for (int k = 0; k < kLeaderPathPoints; ++k) {
    const double t = k == kLeaderPathPoints - 1
                         ? t_end
                         : t_end * static_cast<double>(k) / (kLeaderPathPoints - 1);
    model.references.Evaluate(t, scratch, h.data(), h_dot.data(), h_ddot.data(), leader);
    if (std::isfinite(leader[0].v) && std::isfinite(leader[1].v)) {
      leader_path_.push_back({leader[0].v, leader[1].v});
    }
  }
  if (constrained_) SetConstraintGrid(scenario);
}

std::string RunTopics::Message(TopicKind kind, const Frame& frame) {
  switch (kind) {
    case TopicKind::kScene:
      return Scene(frame);
    case TopicKind::kTransforms:
      return Transforms(frame);
    case TopicKind::kMetrics:
      return Metrics(frame);
    case TopicKind::kLeaderPath:
      return LeaderPath(frame);
  }
  throw std::logic_error("RunTopics::Message: an unknown kind");
}

void RunTopics::SetConstraintGrid(const Scenario& scenario) {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  bool any = false;
  const auto add = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = any ? std::min(x0, x) : x;
    x1 = any ? std::max(x1, x) : x;
    y0 = any ? std::min(y0, y) : y;
    y1 = any ? std::max(y1, y) : y;
    any = true;
  };
  for (const RobotInitial& r : scenario.robots) add(r.x, r.y);
  for (const auto& p : leader_path_) add(p[0], p[1]);
  if (region_) {
    add(region_->outer.x_lo, region_->outer.y_lo);
    add(region_->outer.x_hi, region_->outer.y_hi);
  }
  const double margin = std::max({x1 - x0, y1 - y0, 1.0}) / 2;
  constraint_grid_ = {x0 - margin, x1 + margin,   y0 - margin,
                      y1 + margin, kLevelSetGrid, kLevelSetGrid};
  constraints_move_ = LevelSetsMove(scenario);
  level_sets_ = SampleConstraintLevelSets(scenario, 0, constraint_grid_);
}

void RunTopics::AppendConstraints(std::string& out, std::uint64_t ns, const Frame& frame) {
  if (constraints_move_)
    level_sets_ = SampleConstraintLevelSets(*constrained_, frame.t, constraint_grid_);
  std::string lines = "[";
  std::vector<std::array<double, 2>> points;
  for (const ConstraintLevelSet& set : level_sets_) {
    const auto k = static_cast<std::size_t>(set.constraint);
    const bool active = k < frame.constraints.size() && frame.constraints[k].active;
    for (const LevelSetCurve& curve : set.curves) {
      points.clear();
      for (const auto& s : curve.segments) {
        points.push_back({s[0], s[1]});
        points.push_back({s[2], s[3]});
      }
      if (lines.size() > 1) lines += ',';
      AppendLine(lines, 2, points, active ? 0.95 : 0.55, 0.55, active ? 0.1 : 0.55);
    }
  }
  lines += ']';
  out += ',';
  AppendEntity(out, ns, "constraints", false, lines);
}

std::string RunTopics::Scene(const Frame& frame) {
  const std::uint64_t ns = TimeNanoseconds(frame.t);
  std::string arrows = "[";
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    if (i > 0) arrows += ',';
    arrows += R"({"pose":)";
    AppendPose(arrows, r.x, r.y, r.theta);
    arrows += R"(,"shaft_length":)";
    AppendJsonNumber(arrows, 0.7 * kArrowLength);
    arrows += R"(,"shaft_diameter":)";
    AppendJsonNumber(arrows, 0.12 * kArrowLength);
    arrows += R"(,"head_length":)";
    AppendJsonNumber(arrows, 0.3 * kArrowLength);
    arrows += R"(,"head_diameter":)";
    AppendJsonNumber(arrows, 0.3 * kArrowLength);
    arrows += R"(,"color":)";
    if (i == 0) {
      AppendColor(arrows, 0.86, 0.2, 0.18, 1);  // the leader
    } else {
      AppendColor(arrows, 0.13, 0.4, 0.8, 1);
    }
    arrows += '}';
  }
  arrows += ']';
  std::string out = R"({"deletions":[],"entities":[)";
  AppendEntity(out, ns, "robots", true, arrows);
  if (region_) {
    // Orange while the region force acts (the flag held from this frame), grey otherwise.
    const double r = frame.region_active ? 0.95 : 0.55;
    const double g = frame.region_active ? 0.55 : 0.55;
    const double b = frame.region_active ? 0.1 : 0.55;
    std::string lines = "[";
    AppendLine(lines, 1, Corners(region_->outer), r, g, b);
    lines += ',';
    AppendLine(lines, 1, Corners(region_->inner), r, g, b);
    lines += ']';
    out += ',';
    AppendEntity(out, ns, "region", false, lines);
  }
  if (constrained_) AppendConstraints(out, ns, frame);
  out += "]}";
  return out;
}

std::string RunTopics::Transforms(const Frame& frame) const {
  const std::uint64_t ns = TimeNanoseconds(frame.t);
  const std::string prefix = "run_" + run_ + "/robot_";
  std::string out = R"({"transforms":[)";
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    if (i > 0) out += ',';
    out += R"({"timestamp":)";
    AppendTime(out, ns);
    out += R"(,"parent_frame_id":"world","child_frame_id":")";
    out += prefix;
    out += std::to_string(i);
    out += R"(","translation":{"x":)";
    AppendJsonNumber(out, r.x);
    out += R"(,"y":)";
    AppendJsonNumber(out, r.y);
    out += R"(,"z":0},"rotation":{"x":0,"y":0,"z":)";
    AppendJsonNumber(out, std::sin(r.theta / 2));
    out += R"(,"w":)";
    AppendJsonNumber(out, std::cos(r.theta / 2));
    out += "}}";
  }
  out += "]}";
  return out;
}

std::string RunTopics::Metrics(const Frame& frame) {
  q_.resize(3 * frame.robots.size());
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    q_[3 * i] = frame.robots[i].x;
    q_[3 * i + 1] = frame.robots[i].y;
    q_[3 * i + 2] = frame.robots[i].theta;
  }
  const ClosestPair closest = closest_pair_.Find(q_.data(), static_cast<int>(frame.robots.size()));
  std::string out = R"({"timestamp":)";
  AppendTime(out, TimeNanoseconds(frame.t));
  out += R"(,"t":)";
  AppendJsonNumber(out, frame.t);
  out += R"(,"frame":)";
  out += std::to_string(frame.index);
  AppendColumn(out, "e_norm", frame, &RobotSample::e_norm);
  out += R"(,"e_norm_total":)";
  AppendJsonNumber(out, frame.e_norm_total);
  AppendColumn(out, "uce_r", frame, &RobotSample::uce_r);
  AppendColumn(out, "uce_l", frame, &RobotSample::uce_l);
  AppendColumn(out, "uci_r", frame, &RobotSample::uci_r);
  AppendColumn(out, "uci_l", frame, &RobotSample::uci_l);
  out += frame.region_active ? R"(,"region_active":true)" : R"(,"region_active":false)";
  out += R"(,"min_robot_distance":)";
  AppendJsonNumber(out, closest.distance);  // null with a single robot
  out += '}';
  return out;
}

std::string RunTopics::LeaderPath(const Frame& frame) const {
  std::string out = R"({"deletions":[],"entities":[)";
  if (!leader_path_.empty()) {
    std::string lines = "[";
    AppendLine(lines, 0, leader_path_, 0.86, 0.2, 0.18);
    lines += ']';
    AppendEntity(out, TimeNanoseconds(frame.t), "leader_path", false, lines);
  }
  out += "]}";
  return out;
}

std::optional<RegionConfig> RegionOfControls(const nlohmann::json& controls) {
  const auto it = controls.find("region");
  if (it == controls.end() || !it->is_object()) return std::nullopt;
  const auto box = [](const nlohmann::json& b) {
    return Box{b.at("x").at(0).get<double>(), b.at("x").at(1).get<double>(),
               b.at("y").at(0).get<double>(), b.at("y").at(1).get<double>()};
  };
  RegionConfig region;
  region.enforce = it->value("enforce", true);
  region.outer = box(it->at("outer"));
  region.inner = box(it->at("inner"));
  return region;
}

}  // namespace guk::foxglove
