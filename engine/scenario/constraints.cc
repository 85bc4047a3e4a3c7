#include "engine/scenario/constraints.h"

#include <cmath>
#include <set>
#include <string>

#include "engine/closest_pair.h"
#include "engine/expr/state_expression.h"
#include "engine/user_constraints.h"

namespace guk::detail {

namespace {

using nlohmann::json;

// [lo, hi] with null for an unbounded side.
struct Bounds {
  std::optional<double> lo, hi;
};

std::optional<Bounds> ReadBounds(const json& value, const std::string& path, Errors& errors) {
  if (!value.is_array() || value.size() != 2) {
    errors.push_back(
        {path, "must be [lo, hi] with a number or null for each side, got " + Describe(value)});
    return std::nullopt;
  }
  Bounds bounds;
  bool ok = true;
  for (int side = 0; side < 2; ++side) {
    const json& entry = value[static_cast<std::size_t>(side)];
    if (entry.is_null()) continue;
    auto number = ReadNumber(entry, Pointer(path, side), Bound::kAny, errors);
    ok = ok && number.has_value();
    (side == 0 ? bounds.lo : bounds.hi) = number;
  }
  if (!ok) return std::nullopt;
  if (!bounds.lo && !bounds.hi) {
    errors.push_back({path, "must bound at least one side, got [null, null]"});
    return std::nullopt;
  }
  return bounds;
}

void ReadRobots(const ObjectReader& r, int nodes, ConstraintConfig& c) {
  const json* robots = r.Find("robots");
  if (robots == nullptr) return;  // "all"
  const std::string path = r.PathOf("robots");
  if (robots->is_string()) {
    if (*robots == "all") {
      c.robot_set = ConstraintRobots::kAll;
    } else if (*robots == "followers") {
      c.robot_set = ConstraintRobots::kFollowers;
    } else {
      r.errors().push_back({path, "unknown robots " + Quote(robots->get<std::string>()) +
                                      ", valid: \"all\", \"followers\" or a list of robot ids"});
    }
    return;
  }
  if (!robots->is_array() || robots->empty()) {
    r.errors().push_back(
        {path, "must be \"all\", \"followers\" or a non-empty list of robot ids, got " +
                   Describe(*robots)});
    return;
  }
  c.robot_set = ConstraintRobots::kList;
  std::set<long long> seen;
  for (std::size_t k = 0; k < robots->size(); ++k) {
    const std::string entry_path = Pointer(path, k);
    auto id = ReadInteger((*robots)[k], entry_path, r.errors());
    if (!id) continue;
    if (*id < 0 || (nodes > 0 && *id >= nodes)) {
      r.errors().push_back({entry_path, "robot id " + std::to_string(*id) +
                                            " is out of range, the robots are 0 to " +
                                            std::to_string(nodes - 1)});
      continue;
    }
    if (!seen.insert(*id).second) {
      r.errors().push_back({entry_path, "robot " + std::to_string(*id) + " is listed twice"});
      continue;
    }
    c.robot_list.push_back(static_cast<int>(*id));
  }
}

std::string BoundText(const std::optional<double>& lo, const std::optional<double>& hi) {
  std::string text = "[";
  text += lo ? FormatNumber(*lo) : "null";
  text += ", ";
  text += hi ? FormatNumber(*hi) : "null";
  text += "]";
  return text;
}

// Outer ⊃ inner: the same sides bounded, g_o < g_b ≤ g_c < g_f where given.
bool CheckOrdered(const ConstraintConfig& c, const std::string& path, Errors& errors) {
  const std::string inner_path = Pointer(path, "inner");
  const std::string outer = BoundText(c.outer_lo, c.outer_hi);
  const std::string inner = BoundText(c.inner_lo, c.inner_hi);
  if (c.outer_lo.has_value() != c.inner_lo.has_value() ||
      c.outer_hi.has_value() != c.inner_hi.has_value()) {
    errors.push_back(
        {inner_path, "must bound the same sides as outer " + outer + ", got " + inner});
    return false;
  }
  const bool ordered = (!c.outer_lo || *c.outer_lo < *c.inner_lo) &&
                       (!c.outer_hi || *c.inner_hi < *c.outer_hi) &&
                       (!c.inner_lo || !c.inner_hi || *c.inner_lo <= *c.inner_hi);
  if (!ordered) {
    errors.push_back({inner_path, "must lie strictly inside outer " + outer +
                                      " (outer lo < inner lo ≤ inner hi < outer hi), got " +
                                      inner});
    return false;
  }
  return true;
}

std::optional<ConstraintLevel> ReadLevel(const ObjectReader& r, ConstraintLevel fallback) {
  auto level = r.String("level");
  if (!level) return r.Find("level") ? std::nullopt : std::optional(fallback);
  if (*level == "safety") return ConstraintLevel::kSafety;
  if (*level == "formation") return ConstraintLevel::kFormation;
  if (*level == "region") return ConstraintLevel::kRegion;
  r.errors().push_back(
      {r.PathOf("level"), "unknown level " + Quote(*level) + ", valid: safety, formation, region"});
  return std::nullopt;
}

// Compiles the expression as the engine will; false (with the error) when it does not.
bool CompileExpression(const ConstraintConfig& c, const std::string& path, const Scenario& scenario,
                       Errors& errors) {
  std::vector<std::string> let_names;
  for (const NamedSource& let : scenario.formation.lets) let_names.push_back(let.name);
  try {
    StateExpression(c.expression, path, scenario.formation.params, let_names,
                    c.kind == ConstraintKind::kInterval, scenario.nodes(), ExprLimits{});
    return true;
  } catch (const ExprError& e) {
    errors.push_back({e.path().empty() ? path : e.path(), e.message()});
    return false;
  }
}

// Every robot strictly inside the outer bound at t = 0.
void CheckInitialState(const ConstraintConfig& config, const Scenario& scenario, Errors& errors) {
  Scenario one = scenario;
  one.constraints = {config};
  UserConstraints compiled(one);
  const CompiledConstraint& c = compiled.constraints().front();
  const int dof = 3 * scenario.nodes();
  std::vector<double> q(static_cast<std::size_t>(dof)), q_dot(static_cast<std::size_t>(dof));
  for (int i = 0; i < scenario.nodes(); ++i) {
    const RobotInitial& r = scenario.robots[static_cast<std::size_t>(i)];
    q[3 * i] = r.x;
    q[3 * i + 1] = r.y;
    q[3 * i + 2] = r.theta;
    q_dot[3 * i] = r.vx;
    q_dot[3 * i + 1] = r.vy;
    q_dot[3 * i + 2] = r.omega;
  }
  const std::string outer_path = Pointer(config.path, "outer");
  if (c.kind == ConstraintKind::kInterval) {
    std::vector<Jet> lets;
    ExpressionSet::Scratch scratch;
    compiled.EvalLets(0.0, scratch, lets);
    std::vector<StateJet> stack(static_cast<std::size_t>(compiled.max_stack()) + 1);
    for (const int robot : c.robots) {
      const double g =
          c.expression->Evaluate(0.0, q.data(), q_dot.data(), robot, lets.data(), stack.data())
              .along.v;
      if (!c.StrictlyInsideOuter(g)) {
        errors.push_back({outer_path, "robot " + std::to_string(robot) + " starts at g = " +
                                          FormatNumber(g) + ", not strictly inside outer " +
                                          BoundText(config.outer_lo, config.outer_hi)});
        return;
      }
    }
  } else if (c.kind == ConstraintKind::kSeparation) {
    std::vector<double> subset;
    for (const int robot : c.robots) {
      for (int k = 0; k < 3; ++k) subset.push_back(q[3 * robot + k]);
    }
    ClosestPairFinder finder;
    const ClosestPair pair = finder.Find(subset.data(), static_cast<int>(c.robots.size()));
    if (pair.first >= 0 && !(pair.distance > c.outer_lo)) {
      errors.push_back({outer_path, "robots " + std::to_string(c.robots[pair.first]) + " and " +
                                        std::to_string(c.robots[pair.second]) + " start " +
                                        FormatNumber(pair.distance) +
                                        " apart, not more than outer " + FormatNumber(c.outer_lo)});
    }
  }
}

std::optional<ConstraintConfig> ReadConstraint(const json& entry, const std::string& path,
                                               const Scenario& scenario, Errors& errors) {
  if (!ExpectObject(entry, path, "(a constraint)", errors)) return std::nullopt;
  const std::size_t errors_before = errors.size();
  ObjectReader r(entry, path, errors);
  ConstraintConfig c;
  c.path = path;
  auto name = r.String("name");
  if (!r.Find("name")) r.Require("name");
  if (name && name->empty()) errors.push_back({r.PathOf("name"), "must not be empty"});
  if (name) c.name = *name;
  auto kind = r.String("kind");
  if (!r.Find("kind")) r.Require("kind");
  if (!kind) return std::nullopt;
  if (*kind == "equality") {
    c.kind = ConstraintKind::kEquality;
    r.RejectUnknownKeys({"name", "kind", "phi", "alpha", "beta", "level"});
    auto phi = r.Expression("phi");
    if (!r.Find("phi")) r.Require("phi");
    c.expression = phi.value_or("");
    c.alpha = r.Number("alpha", Bound::kPositive).value_or(scenario.gains.alpha);
    c.beta = r.Number("beta", Bound::kPositive).value_or(scenario.gains.beta);
    if (auto level = ReadLevel(r, ConstraintLevel::kFormation)) c.level = *level;
    if (phi) CompileExpression(c, r.PathOf("phi"), scenario, errors);
  } else if (*kind == "interval") {
    c.kind = ConstraintKind::kInterval;
    r.RejectUnknownKeys(
        {"name", "kind", "robots", "g", "outer", "inner", "gamma1", "gamma2", "level", "group"});
    ReadRobots(r, scenario.nodes(), c);
    auto g = r.Expression("g");
    if (!r.Find("g")) r.Require("g");
    c.expression = g.value_or("");
    const json* outer = r.Require("outer");
    const json* inner = r.Require("inner");
    auto outer_bounds = outer ? ReadBounds(*outer, r.PathOf("outer"), errors) : std::nullopt;
    auto inner_bounds = inner ? ReadBounds(*inner, r.PathOf("inner"), errors) : std::nullopt;
    if (outer_bounds && inner_bounds) {
      c.outer_lo = outer_bounds->lo;
      c.outer_hi = outer_bounds->hi;
      c.inner_lo = inner_bounds->lo;
      c.inner_hi = inner_bounds->hi;
      CheckOrdered(c, path, errors);
    }
    c.gamma1 = r.Number("gamma1", Bound::kPositive);
    c.gamma2 = r.Number("gamma2", Bound::kPositive);
    if (auto level = ReadLevel(r, ConstraintLevel::kRegion)) c.level = *level;
    if (auto group = r.String("group")) c.group = *group;
    if (g) CompileExpression(c, r.PathOf("g"), scenario, errors);
  } else if (*kind == "separation") {
    c.kind = ConstraintKind::kSeparation;
    r.RejectUnknownKeys({"name", "kind", "robots", "outer", "inner", "gamma1", "gamma2", "level"});
    ReadRobots(r, scenario.nodes(), c);
    c.outer_lo = r.RequiredNumber("outer", Bound::kPositive);
    c.inner_lo = r.RequiredNumber("inner", Bound::kPositive);
    if (c.outer_lo && c.inner_lo && !(*c.outer_lo < *c.inner_lo)) {
      errors.push_back({r.PathOf("inner"), "must be greater than outer (" +
                                               FormatNumber(*c.outer_lo) + "), got " +
                                               FormatNumber(*c.inner_lo)});
    }
    c.gamma1 = r.Number("gamma1", Bound::kPositive);
    c.gamma2 = r.Number("gamma2", Bound::kPositive);
    if (auto level = ReadLevel(r, ConstraintLevel::kRegion)) c.level = *level;
  } else {
    errors.push_back({r.PathOf("kind"),
                      "unknown kind " + Quote(*kind) + ", valid: equality, interval, separation"});
    return std::nullopt;
  }
  if (errors.size() != errors_before) return std::nullopt;
  return c;
}

}  // namespace

void ReadConstraints(const json& constraints, Scenario& scenario, Errors& errors) {
  const std::string path = "/constraints";
  if (!constraints.is_array()) {
    errors.push_back({path, "must be an array of constraints, got " + Describe(constraints)});
    return;
  }
  std::set<std::string> names;
  const std::size_t errors_before = errors.size();
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const std::string entry_path = Pointer(path, k);
    auto c = ReadConstraint(constraints[k], entry_path, scenario, errors);
    if (!c) continue;
    if (!names.insert(c->name).second) {
      errors.push_back({Pointer(entry_path, "name"),
                        "constraint " + Quote(c->name) + " is named twice (names are unique)"});
      continue;
    }
    scenario.constraints.push_back(std::move(*c));
  }
  if (errors.size() != errors_before) {
    scenario.constraints.clear();
    return;
  }
  for (const ConstraintConfig& c : scenario.constraints) CheckInitialState(c, scenario, errors);
}

}  // namespace guk::detail

namespace guk {

nlohmann::json ConstraintsToJson(const std::vector<ConstraintConfig>& constraints) {
  using nlohmann::json;
  json out = json::array();
  const auto side = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  for (const ConstraintConfig& c : constraints) {
    json entry = {{"name", c.name}};
    const char* level = c.level == ConstraintLevel::kSafety      ? "safety"
                        : c.level == ConstraintLevel::kFormation ? "formation"
                                                                 : "region";
    json robots;
    if (c.robot_set == ConstraintRobots::kAll) robots = "all";
    if (c.robot_set == ConstraintRobots::kFollowers) robots = "followers";
    if (c.robot_set == ConstraintRobots::kList) robots = c.robot_list;
    switch (c.kind) {
      case ConstraintKind::kEquality:
        entry["kind"] = "equality";
        entry["phi"] = c.expression;
        entry["alpha"] = c.alpha;
        entry["beta"] = c.beta;
        break;
      case ConstraintKind::kInterval:
        entry["kind"] = "interval";
        entry["robots"] = robots;
        entry["g"] = c.expression;
        entry["outer"] = json::array({side(c.outer_lo), side(c.outer_hi)});
        entry["inner"] = json::array({side(c.inner_lo), side(c.inner_hi)});
        if (!c.group.empty()) entry["group"] = c.group;
        break;
      case ConstraintKind::kSeparation:
        entry["kind"] = "separation";
        entry["robots"] = robots;
        entry["outer"] = *c.outer_lo;
        entry["inner"] = *c.inner_lo;
        break;
    }
    if (c.gamma1) entry["gamma1"] = *c.gamma1;
    if (c.gamma2) entry["gamma2"] = *c.gamma2;
    entry["level"] = level;
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace guk

namespace guk {

void AddConstraintFigures(const ConstraintSolver& solver, nlohmann::json& summary) {
  using nlohmann::json;
  json figures = json::array();
  const auto& list = solver.constraints().constraints();
  for (std::size_t k = 0; k < list.size(); ++k) {
    const CompiledConstraint& c = list[k];
    const ConstraintFigures& f = solver.figures()[k];
    json entry = {{"name", c.name}, {"frames_active", f.frames_active}};
    if (c.kind == ConstraintKind::kEquality) {
      entry["kind"] = "equality";
      entry["max_abs_phi"] = f.max_abs_phi;
    } else {
      entry["kind"] = c.kind == ConstraintKind::kInterval ? "interval" : "separation";
      entry["min_margin"] = std::isfinite(f.min_margin) ? json(f.min_margin) : json(nullptr);
    }
    figures.push_back(std::move(entry));
  }
  summary["constraints"] = std::move(figures);
  for (const ConstraintConflict& conflict : solver.conflicts()) {
    summary["warnings"].push_back({{"kind", "constraint_conflict"},
                                   {"level", conflict.level},
                                   {"constraints", conflict.names},
                                   {"max_residual", conflict.max_residual},
                                   {"first", {{"t", conflict.first_t}}},
                                   {"count", conflict.count}});
  }
}

}  // namespace guk
