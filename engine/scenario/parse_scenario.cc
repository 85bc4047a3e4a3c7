#include "engine/scenario/scenario_json.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/scenario/constraints.h"
#include "engine/scenario/generators.h"
#include "engine/scenario/reader.h"
#include "engine/scenario/sections.h"

namespace guk {
namespace {

using detail::Bound;
using detail::Describe;
using detail::Errors;
using detail::FormatNumber;
using detail::ObjectReader;
using detail::Pointer;
using detail::Quote;
using nlohmann::json;

constexpr int kVersion = 1;

// Top-level keys in the order of DESIGN §3; errors are reported in this order.
int SectionRank(const std::string& path) {
  if (path.empty()) return 0;
  static const char* const kSections[] = {"version", "name",     "title",  "description",
                                          "robots",  "topology", "leader", "formation",
                                          "gains",   "region",   "sim",    "constraints"};
  const std::string first = path.substr(1, path.find('/', 1) - 1);
  for (int i = 0; i < static_cast<int>(std::size(kSections)); ++i) {
    if (first == kSections[i]) return i + 1;
  }
  return static_cast<int>(std::size(kSections)) + 1;
}

RobotParams ReadParams(const ObjectReader& r, RobotParams params) {
  params.m = r.Number("m", Bound::kPositive).value_or(params.m);
  params.inertia = r.Number("J", Bound::kPositive).value_or(params.inertia);
  params.d = r.Number("d", Bound::kPositive).value_or(params.d);
  params.l = r.Number("l", Bound::kPositive).value_or(params.l);
  return params;
}

RobotInitial ReadRobot(const json& entry, const std::string& path, const RobotParams& params,
                       Errors& errors) {
  RobotInitial robot;
  robot.params = params;
  if (!detail::ExpectObject(entry, path, "{x, y, theta, vx, vy, omega}", errors)) return robot;
  ObjectReader r(entry, path, errors);
  r.RejectUnknownKeys({"x", "y", "theta", "vx", "vy", "omega", "m", "J", "d", "l"});
  robot.x = r.Number("x").value_or(0);
  robot.y = r.Number("y").value_or(0);
  robot.theta = r.Number("theta").value_or(0);
  robot.vx = r.Number("vx").value_or(0);
  robot.vy = r.Number("vy").value_or(0);
  robot.omega = r.Number("omega").value_or(0);
  robot.params = ReadParams(r, params);
  return robot;
}

// [x, y, θ] as three expressions.
std::optional<std::array<std::string, 3>> ReadTriple(const json& value, const std::string& path,
                                                     Errors& errors) {
  if (!value.is_array() || value.size() != 3) {
    const std::string got =
        value.is_array() ? std::to_string(value.size()) + " entries" : Describe(value);
    errors.push_back({path, "must be an array of 3 expressions [x, y, θ], got " + got});
    return std::nullopt;
  }
  std::array<std::string, 3> triple;
  bool ok = true;
  for (std::size_t k = 0; k < 3; ++k) {
    auto source = detail::ReadExpression(value[k], Pointer(path, k), errors);
    ok = ok && source.has_value();
    triple[k] = source.value_or("");
  }
  if (!ok) return std::nullopt;
  return triple;
}

class Parser {
 public:
  Parser(const json& doc, const ScenarioLimits& limits) : doc_(doc), limits_(limits) {}

  ParseResult Run() {
    ParseResult result;
    if (!doc_.is_object()) {
      result.errors.push_back({"", "must be a JSON object (a scenario), got " + Describe(doc_)});
      return result;
    }
    ReadHeader();
    ReadRobots();
    ReadTopology();
    ReadLeader();
    ReadFormation();
    CompileExpressions();
    ReadGains();
    ReadRegion();
    ReadSim();
    ReadConstraints();
    detail::ReadRobustness(doc_, limits_.expr, scenario_, errors_);
    std::stable_sort(errors_.begin(), errors_.end(),
                     [](const ValidationError& a, const ValidationError& b) {
                       return SectionRank(a.path) < SectionRank(b.path);
                     });
    const auto under = [&](std::string_view section) {
      return std::any_of(errors_.begin(), errors_.end(), [&](const ValidationError& error) {
        return error.path == section ||
               (error.path.starts_with(section) && error.path[section.size()] == '/');
      });
    };
    if (!errors_.empty() && KnowsFollowers() && !under("/topology")) {
      GraphSections& graph = result.graph.emplace();
      graph.nodes = scenario_.nodes();
      graph.edges = scenario_.edges;
      graph.leader_links = scenario_.leader_links;
      if (!under("/gains")) graph.gains = scenario_.gains;
    }
    result.errors = std::move(errors_);
    if (result.errors.empty()) result.scenario = std::move(scenario_);
    return result;
  }

 private:
  // The object at a top-level key; an empty object when absent (so that its required fields
  // are reported), nullptr when it is not an object.
  const json* Section(const char* key) {
    static const json kEmpty = json::object();
    auto it = doc_.find(key);
    if (it == doc_.end()) return &kEmpty;
    if (!detail::ExpectObject(*it, Pointer("", key), "", errors_)) return nullptr;
    return &*it;
  }

  bool KnowsFollowers() const { return followers_ >= 1; }

  void ReadHeader() {
    ObjectReader root(doc_, "", errors_);
    root.RejectUnknownKeys({"version", "name", "title", "description", "robots", "topology",
                            "leader", "formation", "gains", "region", "sim", "constraints", "plant",
                            "disturbance", "sensing", "actuation"});
    if (const json* version = root.Require("version")) {
      auto v = detail::ReadInteger(*version, "/version", errors_);
      if (v && *v != kVersion) {
        errors_.push_back({"/version", "unknown version " + std::to_string(*v) +
                                           ", this build reads version " +
                                           std::to_string(kVersion)});
      }
    }
    if (auto name = root.String("name")) {
      const bool bad = name->empty() || name->front() == '.' ||
                       std::any_of(name->begin(), name->end(), [](char c) {
                         return c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20;
                       });
      if (bad) {
        errors_.push_back({"/name",
                           "must be a non-empty folder name without '/', '\\' or control "
                           "characters, not starting with '.', got " +
                               Quote(*name)});
      }
      scenario_.name = *name;
    }
    scenario_.title = root.String("title").value_or("");
    scenario_.description = root.String("description").value_or("");
  }

  void ReadRobots() {
    const json* robots = Section("robots");
    if (robots == nullptr) return;
    ObjectReader r(*robots, "/robots", errors_);
    r.RejectUnknownKeys({"params", "initial"});
    RobotParams params;
    if (const json* p = r.Find("params")) {
      if (detail::ExpectObject(*p, "/robots/params", "{m, J, d, l}", errors_)) {
        const ObjectReader params_reader(*p, "/robots/params", errors_);
        params_reader.RejectUnknownKeys({"m", "J", "d", "l"});
        params = ReadParams(params_reader, params);
      }
    }
    const json* initial = r.Require("initial");
    if (initial == nullptr) return;
    const std::string path = "/robots/initial";
    if (initial->is_array()) {
      if (initial->size() > static_cast<std::size_t>(limits_.max_robots)) {
        errors_.push_back({path, "has " + std::to_string(initial->size()) +
                                     " robots, the limit is " +
                                     std::to_string(limits_.max_robots)});
        return;
      }
      if (initial->size() < 2) {
        errors_.push_back({path, "has " + std::to_string(initial->size()) +
                                     (initial->size() == 1 ? " entry" : " entries") +
                                     ", needs at least 2 (the leader first, then the followers)"});
        return;
      }
      for (std::size_t i = 0; i < initial->size(); ++i) {
        origins_.paths.push_back(Pointer(path, i));
        scenario_.robots.push_back(
            ReadRobot((*initial)[i], origins_.paths.back(), params, errors_));
      }
    } else if (initial->is_object() && initial->contains("generator")) {
      ObjectReader g(*initial, path, errors_);
      g.RejectUnknownKeys({"leader", "generator"});
      const json* leader = g.Find("leader");
      RobotInitial leader_robot;
      leader_robot.params = params;
      if (leader != nullptr) leader_robot = ReadRobot(*leader, g.PathOf("leader"), params, errors_);
      auto followers = detail::ExpandRobotsGenerator(*g.Find("generator"), g.PathOf("generator"),
                                                     params, limits_.max_robots, errors_);
      if (!followers) return;
      origins_.generated = true;
      origins_.paths.push_back(g.PathOf("leader"));
      scenario_.robots.push_back(leader_robot);
      for (const RobotInitial& follower : *followers) {
        origins_.paths.push_back(g.PathOf("generator"));
        scenario_.robots.push_back(follower);
      }
    } else {
      errors_.push_back({path,
                         "must be an array of robots (the leader first) or {\"generator\": …}, "
                         "got " +
                             Describe(*initial)});
      return;
    }
    followers_ = scenario_.followers();
  }

  void ReadTopology() {
    if (const json* topology = Section("topology")) {
      detail::ReadTopology(*topology, KnowsFollowers() ? followers_ : -1, scenario_, errors_);
    }
  }

  void ReadLeader() {
    auto it = doc_.find("leader");
    if (it == doc_.end()) return;  // network mode
    if (!detail::ExpectObject(*it, "/leader", "", errors_)) return;
    ObjectReader r(*it, "/leader", errors_);
    r.RejectUnknownKeys({"mode", "q", "alpha", "beta"});
    LeaderConfig& leader = scenario_.leader;
    leader.alpha = r.Number("alpha", Bound::kPositive);
    leader.beta = r.Number("beta", Bound::kPositive);
    const auto given_mode = r.String("mode");
    if (!given_mode && r.Find("mode") != nullptr) return;  // not a string: reported
    const std::string mode = given_mode.value_or("reference");
    if (mode == "network") {
      leader.mode = LeaderMode::kNetwork;  // the paper read literally: q is not used
      return;
    }
    if (mode != "reference") {
      errors_.push_back(
          {r.PathOf("mode"), "unknown mode " + Quote(mode) + ", valid: reference, network"});
      return;
    }
    leader.mode = LeaderMode::kReference;
    const json* q = r.Find("q");
    if (q == nullptr) {
      errors_.push_back({r.PathOf("q"),
                         "is required in reference mode: [x, y, θ] of the leader's path as "
                         "expressions of t"});
    } else if (auto triple = ReadTriple(*q, r.PathOf("q"), errors_)) {
      leader.q = *triple;
      leader_q_ok_ = true;
    }
  }

  void ReadFormation() {
    const json* formation = Section("formation");
    if (formation == nullptr) return;
    ObjectReader r(*formation, "/formation", errors_);
    r.RejectUnknownKeys({"params", "let", "h"});
    FormationConfig& config = scenario_.formation;
    const std::size_t errors_before = errors_.size();
    if (const json* params = r.Find("params")) {
      if (detail::ExpectObject(*params, r.PathOf("params"), "{name: number}", errors_)) {
        for (const auto& [name, value] : params->items()) {
          auto number =
              detail::ReadNumber(value, Pointer(r.PathOf("params"), name), Bound::kAny, errors_);
          if (number) config.params.push_back({name, *number});
        }
      }
    }
    if (const json* lets = r.Find("let")) {
      if (detail::ExpectObject(*lets, r.PathOf("let"), "{name: expression}", errors_)) {
        for (const auto& [name, value] : lets->items()) {
          const std::string path = Pointer(r.PathOf("let"), name);
          if (auto source = detail::ReadExpression(value, path, errors_)) {
            config.lets.push_back({name, *source, path});
          }
        }
      }
    }
    names_ok_ = errors_.size() == errors_before;
    const json* h = r.Require("h");
    if (h == nullptr) return;
    const std::string path = r.PathOf("h");
    if (h->is_array()) {
      if (KnowsFollowers() && h->size() != static_cast<std::size_t>(followers_)) {
        errors_.push_back({path, "has " + std::to_string(h->size()) + " entries, expected " +
                                     std::to_string(followers_) + " (one per follower)"});
      }
      for (std::size_t i = 0; i < h->size(); ++i) {
        const std::string entry_path = Pointer(path, i);
        auto triple = ReadTriple((*h)[i], entry_path, errors_);
        if (!triple) continue;
        config.h.push_back(*triple);
        config.h_paths.push_back(
            {Pointer(entry_path, 0), Pointer(entry_path, 1), Pointer(entry_path, 2)});
      }
    } else if (h->is_object() && h->contains("generator")) {
      ObjectReader(*h, path, errors_).RejectUnknownKeys({"generator"});
      const std::string generator_path = Pointer(path, "generator");
      auto generated = detail::ExpandFormationGenerator(
          h->at("generator"), generator_path, KnowsFollowers() ? followers_ : -1, errors_);
      if (!generated) return;
      config.generator = std::move(generated->generator);
      generator_sources_ = std::move(generated->sources);
    } else {
      errors_.push_back(
          {path, "must be an array of [x, y, θ] per follower or {\"generator\": …}, got " +
                     Describe(*h)});
    }
  }

  // Every expression compiled once against the formation's params and lets, so that each
  // error is found now rather than when the run starts.
  void CompileExpressions() {
    if (!names_ok_) return;  // a broken param or let would make every use look unknown
    const FormationConfig& formation = scenario_.formation;
    auto report = [&](const ExprError& e) {
      errors_.push_back({e.path().empty() ? "/formation" : e.path(), e.message()});
    };
    try {
      ExpressionSet set(formation.params, formation.lets, limits_.expr);
      auto add = [&](const std::string& source, const std::string& path) {
        try {
          set.Add(source, path);
          return true;
        } catch (const ExprError& e) {
          report(e);
          return false;
        }
      };
      if (scenario_.leader.mode == LeaderMode::kReference && leader_q_ok_) {
        for (int k = 0; k < 3; ++k) add(scenario_.leader.q[k], Pointer("/leader/q", k));
      }
      bool generator_ok = true;
      for (const NamedSource& source : generator_sources_) {
        generator_ok = add(source.source, source.path) && generator_ok;
      }
      if (!generator_ok) return;
      // A generator's h is its expressions in closed form: nothing more to compile.
      for (std::size_t i = 0; i < formation.h.size(); ++i) {
        for (int k = 0; k < 3; ++k) add(formation.h[i][k], formation.h_paths[i][k]);
      }
    } catch (const ExprError& e) {
      report(e);
    }
  }

  void ReadGains() {
    const json* gains = Section("gains");
    if (gains == nullptr) return;
    ObjectReader r(*gains, "/gains", errors_);
    r.RejectUnknownKeys({"alpha", "beta", "gamma1", "gamma2"});
    scenario_.gains.alpha = r.RequiredNumber("alpha", Bound::kPositive).value_or(0);
    scenario_.gains.beta = r.RequiredNumber("beta", Bound::kPositive).value_or(0);
    scenario_.gains.gamma1 = r.Number("gamma1", Bound::kPositive).value_or(1);
    scenario_.gains.gamma2 = r.Number("gamma2", Bound::kPositive).value_or(1);
  }

  void ReadRegion() {
    auto it = doc_.find("region");
    if (it == doc_.end()) return;
    scenario_.region = detail::ReadRegion(*it, scenario_.robots, origins_, errors_);
  }

  // After robots, formation and gains: a constraint's defaults and names come from them, and
  // its expressions are checked only once those read cleanly.
  void ReadConstraints() {
    auto it = doc_.find("constraints");
    if (it == doc_.end()) return;
    if (!errors_.empty()) return;
    detail::ReadConstraints(*it, scenario_, errors_);
  }

  void ReadSim() {
    const json* sim_json = Section("sim");
    if (sim_json == nullptr) return;
    ObjectReader r(*sim_json, "/sim", errors_);
    r.RejectUnknownKeys({"t_end", "dt_out", "control_dt", "rtol", "atol", "actuation"});
    SimConfig& sim = scenario_.sim;
    auto t_end = r.RequiredNumber("t_end", Bound::kPositive);
    auto dt_out = r.Number("dt_out", Bound::kPositive);
    auto control_dt = r.Number("control_dt", Bound::kPositive);
    const bool steps_ok = (dt_out || !r.Find("dt_out")) && (control_dt || !r.Find("control_dt"));
    sim.t_end = t_end.value_or(0);
    sim.dt_out = dt_out.value_or(sim.dt_out);
    sim.control_dt = control_dt.value_or(sim.control_dt);
    sim.rtol = r.Number("rtol", Bound::kPositive).value_or(sim.rtol);
    sim.atol = r.Number("atol", Bound::kPositive).value_or(sim.atol);
    if (auto actuation = r.String("actuation")) {
      if (*actuation == "ideal") {
        sim.actuation = Actuation::kIdeal;
      } else if (*actuation == "wheels") {
        sim.actuation = Actuation::kWheels;
      } else {
        errors_.push_back({r.PathOf("actuation"),
                           "unknown actuation " + Quote(*actuation) + ", valid: ideal, wheels"});
      }
    }
    if (!steps_ok) return;
    if (sim.control_dt > sim.dt_out) {
      errors_.push_back({r.PathOf("control_dt"), "must be ≤ dt_out (" + FormatNumber(sim.dt_out) +
                                                     "), got " + FormatNumber(sim.control_dt)});
    } else {
      const double ratio = sim.dt_out / sim.control_dt;
      if (std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
        errors_.push_back(
            {r.PathOf("control_dt"), "must divide dt_out (" + FormatNumber(sim.dt_out) +
                                         ") into a whole number of control steps, got " +
                                         FormatNumber(sim.control_dt) +
                                         " (dt_out/control_dt = " + FormatNumber(ratio) + ")"});
      }
    }
    // Control instants exist only while a region is enforced (DESIGN §2 "Switching"); a run
    // whose region a live `set` enforces later is still cut short by the stop flag.
    const bool enforced = scenario_.region && scenario_.region->enforce;
    if (t_end && enforced && sim.t_end / sim.control_dt > limits_.max_control_instants) {
      errors_.push_back({r.PathOf("control_dt"),
                         "t_end / control_dt = " + FormatNumber(sim.t_end / sim.control_dt) +
                             " control instants, the limit is " +
                             FormatNumber(limits_.max_control_instants) +
                             ": raise control_dt or shorten t_end"});
    }
    if (!t_end || !KnowsFollowers()) return;
    const double frames = std::floor(sim.t_end / sim.dt_out + 1e-9) + 1;
    const double robot_frames = frames * scenario_.nodes();
    if (robot_frames > limits_.max_robot_frames) {
      errors_.push_back(
          {"/sim", std::to_string(scenario_.nodes()) + " robots × " + FormatNumber(frames) +
                       " frames = " + FormatNumber(robot_frames) + " robot-frames, the limit is " +
                       FormatNumber(limits_.max_robot_frames) + ": raise dt_out or shorten t_end"});
    }
  }

  const json& doc_;
  const ScenarioLimits& limits_;
  Errors errors_;
  Scenario scenario_;
  int followers_ = -1;            // n, once robots.initial is valid
  detail::RobotOrigins origins_;  // where each robot's initial state was given
  bool leader_q_ok_ = false;
  bool names_ok_ = false;                       // formation params and lets read cleanly
  std::vector<NamedSource> generator_sources_;  // formation.h.generator's own expressions
};

}  // namespace

ParseResult ParseScenario(const nlohmann::json& doc, const ScenarioLimits& limits) {
  return Parser(doc, limits).Run();
}

}  // namespace guk
