// Making a sweep's points: the parameter values of point k (a list entry, a grid index, random
// draws), applied to the base document, parsed as an ordinary scenario.

#include <cmath>
#include <set>

#include "engine/scenario/reader.h"
#include "engine/scenario/samples_csv.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/sweep.h"

namespace guk {

namespace {

using detail::Describe;
using nlohmann::json;

constexpr std::size_t kMaxErrors = 50;

bool IsGain(std::string_view key) {
  return key == "alpha" || key == "beta" || key == "gamma1" || key == "gamma2";
}

// The grid's value indices of point k: the last parameter varies fastest.
std::vector<std::size_t> GridIndices(const SweepPlan& plan, std::size_t k) {
  std::vector<std::size_t> indices(plan.grid.size());
  for (std::size_t j = plan.grid.size(); j-- > 0;) {
    indices[j] = k % plan.grid[j].second.size();
    k /= plan.grid[j].second.size();
  }
  return indices;
}

json DrawPoint(const SweepPlan& plan, SweepRandom& random) {
  json point = json::object();
  for (const auto& [key, d] : plan.distributions) {
    if (IsGain(key) || IsPointerParameter(key)) {
      point[key] = random.Draw(d);
    } else if (key == "initial.position") {
      json list = json::array();
      for (int i = 0; i < plan.followers; ++i) {
        const double dx = random.Draw(d);
        const double dy = random.Draw(d);
        list.push_back({dx, dy});
      }
      point[key] = std::move(list);
    } else {
      json list = json::array();
      for (int i = 0; i < plan.followers; ++i) list.push_back(random.Draw(d));
      point[key] = std::move(list);
    }
  }
  return point;
}

// "alpha=2,beta=1"; "point K" when a value is a list or a parameter is a pointer (a name and a
// folder hold no '/').
std::string LabelOf(const json& params, std::size_t k) {
  std::string label;
  for (const auto& [key, value] : params.items()) {
    if (!value.is_number() || IsPointerParameter(key)) return "point " + std::to_string(k);
    if (!label.empty()) label += ',';
    label += key + "=";
    AppendNumber(label, value.get<double>());
  }
  return label.empty() ? "base" : label;
}

// Where a parameter of point k came from, for its errors.
std::string Origin(const SweepPlan& plan, std::size_t k, const std::string& key) {
  const std::string token = ParameterToken(key);
  if (plan.kind == SweepKind::kPoints) return "/points/" + std::to_string(k) + "/" + token;
  if (plan.kind == SweepKind::kRandom) return "/random/" + token;
  if (plan.kind == SweepKind::kOptimize) return "/optimize/parameters/" + token;
  const std::vector<std::size_t> indices = GridIndices(plan, k);
  for (std::size_t j = 0; j < plan.grid.size(); ++j) {
    if (plan.grid[j].first == key) return "/grid/" + token + "/" + std::to_string(indices[j]);
  }
  return "/grid/" + token;
}

// The scenario path a parameter writes: /gains/alpha, the pointer itself; empty for initial.*.
std::string WrittenPath(const std::string& key) {
  if (IsGain(key)) return "/gains/" + key;
  return IsPointerParameter(key) ? key : "";
}

// Replaces the value at a pointer parameter's place in doc. Objects on the way that the base
// leaves out are made (the scenario's own check then says whether the key is one it knows); a
// list is indexed only within its length, and a number or a name has nothing inside it.
bool WriteAtPointer(json& doc, const std::string& key, const json& value, const std::string& at,
                    std::vector<ValidationError>& errors) {
  // The reference tokens, ~1 read as '/' and ~0 as '~' (the pointer parsed before this).
  std::vector<std::string> tokens(1);
  for (std::size_t i = 1; i < key.size(); ++i) {
    if (key[i] == '/') {
      tokens.emplace_back();
    } else if (key[i] == '~' && i + 1 < key.size()) {
      tokens.back() += key[++i] == '1' ? '/' : '~';
    } else {
      tokens.back() += key[i];
    }
  }
  json* node = &doc;
  std::string walked;
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string& token = tokens[i];
    const bool last = i + 1 == tokens.size();
    if (node->is_null()) *node = json::object();
    if (node->is_object()) {
      node = &(*node)[token];
    } else if (node->is_array()) {
      const bool digits = !token.empty() && token.size() < 10 &&
                          token.find_first_not_of("0123456789") == std::string::npos &&
                          (token == "0" || token[0] != '0');
      if (!digits || std::stoul(token) >= node->size()) {
        const std::string range =
            node->empty() ? "it is empty" : "an index is 0 to " + std::to_string(node->size() - 1);
        errors.push_back({at, "the scenario's " + walked + " is a list of " +
                                  std::to_string(node->size()) + " values; '" + token +
                                  "' is not an index into it (" + range + ")"});
        return false;
      }
      node = &(*node)[std::stoul(token)];
    } else {
      errors.push_back({at, "the scenario's " + walked + " is " + Describe(*node) +
                                ", which has no '" + token + "' inside it"});
      return false;
    }
    walked += '/';
    walked += ParameterToken(token);
    if (last) *node = value;
  }
  return true;
}

// The displacement of follower i (0-based) from a value: one number for all, or a list.
std::optional<json> FollowerValue(const json& value, int i, int followers, const std::string& at,
                                  std::vector<ValidationError>& errors) {
  if (value.is_number()) return value;
  if (value.is_array() && value.size() == static_cast<std::size_t>(followers)) return value[i];
  if (i == 0) {
    errors.push_back({at, "must be a number (for every follower) or a list of " +
                              std::to_string(followers) + " (one per follower), got " +
                              Describe(value)});
  }
  return std::nullopt;
}

double NumberOr(const json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<double>() : 0.0;
}

// A drawn value as written in a message: JSON's dump would print ±inf and NaN as null.
std::string DrawText(const json& value) {
  return value.is_number() ? FormatNumber(value.get<double>()) : value.dump();
}

bool Finite(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

// Writes the point's values into doc; false (with errors) when a value has the wrong shape.
bool Apply(const SweepPlan& plan, std::size_t k, const json& params, json& doc,
           std::vector<ValidationError>& errors) {
  const std::size_t before = errors.size();
  if (!params.is_object()) {
    // Only a listed point can be something else than an object.
    errors.push_back({"/points/" + std::to_string(k),
                      "must be an object of parameters, e.g. {\"alpha\": 2, \"beta\": 1}"});
    return false;
  }
  for (const auto& [key, value] : params.items()) {
    if (!IsSweepParameter(key)) {
      std::string valid;
      for (std::string_view p : kSweepParameters) {
        valid += (valid.empty() ? "" : ", ") + std::string(p);
      }
      errors.push_back({Origin(plan, k, key),
                        "unknown gain '" + key + "'; valid parameters: " + valid +
                            " or a JSON pointer into the scenario such as /formation/params/w"});
    }
  }
  // In the canonical order, so initial.speed goes along the heading initial.theta left.
  for (std::string_view name : kSweepParameters) {
    const std::string key(name);
    if (!params.contains(key)) continue;
    const json& value = params[key];
    const std::string at = Origin(plan, k, key);
    if (IsGain(key)) {
      if (!value.is_number()) {
        errors.push_back({at, "must be a number, got " + value.dump()});
      } else {
        doc["gains"][key] = value;
      }
      continue;
    }
    json& initial = doc["robots"]["initial"];
    for (int i = 0; i < plan.followers; ++i) {
      const auto v = FollowerValue(value, i, plan.followers, at, errors);
      if (!v) break;
      json& robot = initial[static_cast<std::size_t>(i) + 1];
      if (key == "initial.position") {
        const bool pair = v->is_array() && v->size() == 2 && Finite((*v)[0]) && Finite((*v)[1]);
        if (!Finite(*v) && !pair) {
          errors.push_back({at + (value.is_array() ? "/" + std::to_string(i) : ""),
                            "must be a displacement d (x and y) or [dx, dy], got " + Describe(*v)});
          break;
        }
        robot["x"] = NumberOr(robot, "x") + (pair ? (*v)[0].get<double>() : v->get<double>());
        robot["y"] = NumberOr(robot, "y") + (pair ? (*v)[1].get<double>() : v->get<double>());
        continue;
      }
      if (!Finite(*v)) {
        errors.push_back({at + (value.is_array() ? "/" + std::to_string(i) : ""),
                          "must be a number, got " + Describe(*v)});
        break;
      }
      const double d = v->get<double>();
      if (key == "initial.theta") {
        robot["theta"] = NumberOr(robot, "theta") + d;
      } else {  // initial.speed: along the heading the robot starts with
        const double theta = NumberOr(robot, "theta");
        robot["vx"] = NumberOr(robot, "vx") + d * std::cos(theta);
        robot["vy"] = NumberOr(robot, "vy") + d * std::sin(theta);
      }
    }
  }
  // The pointers after the named parameters, each writing over what came before.
  for (const std::string& key : CanonicalParameters(params)) {
    if (!IsPointerParameter(key)) continue;
    // An error about the pointer itself is the parameter's, not one of its grid values'.
    const std::string at =
        plan.kind == SweepKind::kGrid ? "/grid/" + ParameterToken(key) : Origin(plan, k, key);
    if (key == "/") {
      errors.push_back({at, "a parameter's JSON pointer must name a value inside the scenario"});
      continue;
    }
    try {
      (void)json::json_pointer(key);
    } catch (const json::exception&) {
      errors.push_back({at, "is not a JSON pointer (RFC 6901): '~' must be followed by 0 or 1"});
      continue;
    }
    if (key == "/name" || key == "/kind") {
      errors.push_back({at, "the point's " + key.substr(1) + " is the sweep's; set another value"});
      continue;
    }
    WriteAtPointer(doc, key, params[key], at, errors);
  }
  return errors.size() == before;
}

}  // namespace

std::vector<json> PointParameters(const SweepPlan& plan) {
  std::vector<json> out;
  if (plan.kind == SweepKind::kOptimize) return out;
  out.reserve(plan.count);
  if (plan.kind == SweepKind::kPoints) {
    for (std::size_t k = 0; k < plan.count; ++k) out.push_back(plan.points[k]);
  } else if (plan.kind == SweepKind::kGrid) {
    for (std::size_t k = 0; k < plan.count; ++k) out.push_back(PointParameters(plan, k));
  } else {
    SweepRandom random(plan.seed);
    for (std::size_t k = 0; k < plan.count; ++k) out.push_back(DrawPoint(plan, random));
  }
  return out;
}

json PointParameters(const SweepPlan& plan, std::size_t k) {
  if (plan.kind == SweepKind::kPoints) return plan.points.at(k);
  if (plan.kind == SweepKind::kOptimize) return json::object();
  if (plan.kind == SweepKind::kGrid) {
    const std::vector<std::size_t> indices = GridIndices(plan, k);
    json point = json::object();
    for (std::size_t j = 0; j < plan.grid.size(); ++j) {
      point[plan.grid[j].first] = plan.grid[j].second[indices[j]];
    }
    return point;
  }
  // One stream for the whole study: point k follows the draws of points 0 … k − 1.
  SweepRandom random(plan.seed);
  for (std::size_t j = 0; j < k; ++j) DrawPoint(plan, random);
  return DrawPoint(plan, random);
}

PointResult MakePoint(const SweepPlan& plan, std::size_t k, const json& params) {
  PointResult out;
  json doc = plan.base;
  if (!Apply(plan, k, params, doc, out.errors)) return out;
  const std::string label = LabelOf(params, k);
  doc["name"] = plan.name + " [" + label + "]";
  ParseResult parsed = ParseScenario(doc, plan.limits.scenario);
  if (!parsed.scenario) {
    for (const ValidationError& error : parsed.errors) {
      // A value the point set is the point's error; anything else is the scenario's.
      std::string key, longest;  // the most specific value that holds the error's path
      for (const auto& [name, value] : params.items()) {
        const std::string written = WrittenPath(name);
        if (!written.empty() && written.size() > longest.size() &&
            (error.path == written || error.path.starts_with(written + "/"))) {
          key = name;
          longest = written;
        }
      }
      if (!key.empty()) {
        const std::string drew =
            plan.kind == SweepKind::kRandom || plan.kind == SweepKind::kOptimize
                ? "point " + std::to_string(k) +
                      (plan.kind == SweepKind::kRandom ? " drew " : " tried ") +
                      DrawText(params[key]) + ": "
                : "";
        out.errors.push_back({Origin(plan, k, key), drew + error.message});
      } else {
        out.errors.push_back({"/scenario" + error.path, error.message + " (point " + label + ")"});
      }
    }
    return out;
  }
  out.point = SweepPoint{k, label, params, std::move(doc), std::move(*parsed.scenario)};
  return out;
}

namespace {

// Adds errors not listed yet (a grid's bad value fails every point that uses it).
bool Collect(std::vector<ValidationError>& into, std::set<std::string>& seen,
             const std::vector<ValidationError>& errors) {
  for (const ValidationError& e : errors) {
    if (seen.insert(e.path + '\n' + e.message).second) into.push_back(e);
    if (into.size() >= kMaxErrors) return false;
  }
  return true;
}

}  // namespace

SweepExpansion ExpandSweep(const SweepPlan& plan) {
  SweepExpansion out;
  out.name = plan.name;
  out.errors = plan.errors;
  if (!out.errors.empty()) return out;
  std::set<std::string> seen;
  std::vector<json> params = PointParameters(plan);
  out.points.reserve(params.size());
  for (std::size_t k = 0; k < params.size(); ++k) {
    PointResult point = MakePoint(plan, k, params[k]);
    if (!Collect(out.errors, seen, point.errors)) break;
    if (point.point && out.errors.empty()) out.points.push_back(std::move(*point.point));
  }
  if (!out.errors.empty()) out.points.clear();
  return out;
}

SweepExpansion ExpandSweep(const json& sweep, const ScenarioResolver& resolve,
                           const SweepLimits& limits) {
  return ExpandSweep(PlanSweep(sweep, resolve, limits));
}

std::vector<ValidationError> CheckEveryPoint(const SweepPlan& plan,
                                             const std::vector<json>& params) {
  std::vector<ValidationError> errors = plan.errors;
  if (!errors.empty()) return errors;
  std::set<std::string> seen;
  for (std::size_t k = 0; k < params.size(); ++k) {
    if (!Collect(errors, seen, MakePoint(plan, k, params[k]).errors)) break;
  }
  return errors;
}

}  // namespace guk
