// Planning a sweep: the base scenario parsed once, the definition checked, the number of points
// known before any point is made (sweep_point.cc makes them).

#include "engine/scenario/sweep.h"

#include <cmath>
#include <limits>

#include "engine/scenario/reader.h"
#include "engine/scenario/scenario_json.h"

namespace guk {

namespace {

using detail::Describe;
using nlohmann::json;

std::string ParameterList() {
  std::string out;
  for (std::string_view p : kSweepParameters) {
    if (!out.empty()) out += ", ";
    out += p;
  }
  return out + " or a JSON pointer into the scenario such as /formation/params/w";
}

// A pointer parameter's own errors: it must parse, and it may not replace the whole scenario.
bool CheckPointer(const std::string& key, const std::string& at,
                  std::vector<ValidationError>& errors) {
  if (!IsPointerParameter(key)) return true;
  if (key == "/") {
    errors.push_back({at, "a parameter's JSON pointer must name a value inside the scenario"});
    return false;
  }
  try {
    (void)json::json_pointer(key);
  } catch (const json::exception&) {
    errors.push_back({at, "is not a JSON pointer (RFC 6901): '~' must be followed by 0 or 1"});
    return false;
  }
  return true;
}

void PlanGrid(const json& grid, SweepPlan& plan) {
  if (!grid.is_object() || grid.empty()) {
    plan.errors.push_back(
        {"/grid", "must be an object of value lists, e.g. {\"alpha\": [1, 2], \"beta\": [1]}"});
    return;
  }
  for (const auto& [key, values] : grid.items()) {
    if (!IsSweepParameter(key)) {
      plan.errors.push_back(
          {"/grid/" + ParameterToken(key),
           "unknown parameter '" + key + "'; valid parameters: " + ParameterList()});
    }
  }
  std::size_t count = 1;
  for (const std::string& key : CanonicalParameters(grid)) {
    const auto it = grid.find(key);
    const std::string path = "/grid/" + ParameterToken(key);
    if (!CheckPointer(key, path, plan.errors)) continue;
    if (!it->is_array() || it->empty()) {
      plan.errors.push_back({path, "must be a non-empty list of numbers, got " + Describe(*it)});
      continue;
    }
    std::vector<json> values;  // as written: 2 stays 2, not 2.0
    for (std::size_t i = 0; i < it->size(); ++i) {
      const json& v = (*it)[i];
      // A pointer may set any value (a number, a name, a list); a named parameter a number.
      if (!IsPointerParameter(key) && (!v.is_number() || !std::isfinite(v.get<double>()))) {
        plan.errors.push_back(
            {path + "/" + std::to_string(i), "must be a number, got " + Describe(v)});
        continue;
      }
      values.push_back(v);
    }
    // The product is checked as it grows: it must not overflow before it is compared.
    if (values.size() > plan.limits.max_points / count) {
      plan.errors.push_back({"/grid", "expands to more than " +
                                          std::to_string(plan.limits.max_points) +
                                          " points (the limit); use fewer values"});
      return;
    }
    count *= values.size();
    plan.grid.emplace_back(key, std::move(values));
  }
  plan.count = plan.errors.empty() ? count : 0;
}

std::optional<ParameterDistribution> ReadDistribution(const json& spec, const std::string& path,
                                                      std::vector<ValidationError>& errors) {
  const char* const hint = "must be {\"uniform\": [a, b]} or {\"normal\": [mean, sigma]}";
  if (!spec.is_object() || spec.size() != 1) {
    errors.push_back({path, std::string(hint) + ", got " + Describe(spec)});
    return std::nullopt;
  }
  const std::string name = spec.begin().key();
  const json& range = spec.begin().value();
  ParameterDistribution d;
  if (name == "uniform") {
    d.kind = Distribution::kUniform;
  } else if (name == "normal") {
    d.kind = Distribution::kNormal;
  } else {
    errors.push_back({path + "/" + name, "unknown distribution '" + name + "'; " + hint});
    return std::nullopt;
  }
  const std::string at = path + "/" + name;
  if (!range.is_array() || range.size() != 2 || !range[0].is_number() || !range[1].is_number() ||
      !std::isfinite(range[0].get<double>()) || !std::isfinite(range[1].get<double>())) {
    errors.push_back({at, "must be two numbers, got " + Describe(range)});
    return std::nullopt;
  }
  d.a = range[0].get<double>();
  d.b = range[1].get<double>();
  if (d.kind == Distribution::kUniform && !(d.a <= d.b)) {
    errors.push_back({at, "must be [a, b] with a <= b, got " + range.dump()});
    return std::nullopt;
  }
  if (d.kind == Distribution::kNormal && !(d.b >= 0)) {
    errors.push_back({at + "/1", "sigma must be >= 0, got " + range[1].dump()});
    return std::nullopt;
  }
  // Every draw must be a finite number: a + (b − a)·u needs b − a finite, and μ + σ·z, with
  // |z| up to kMaxStandardNormalDraw, |μ| + σ·z finite.
  constexpr double kLargest = std::numeric_limits<double>::max();
  if (d.kind == Distribution::kUniform && !std::isfinite(d.b - d.a)) {
    errors.push_back({at, "b - a = " + FormatNumber(d.b) + " - " + FormatNumber(d.a) +
                              " overflows to +inf, so the draws a + (b - a)·u are not finite "
                              "numbers; the width must be at most " +
                              FormatNumber(kLargest)});
    return std::nullopt;
  }
  if (d.kind == Distribution::kNormal &&
      !(std::abs(d.a) + d.b * kMaxStandardNormalDraw <= kLargest)) {
    errors.push_back(
        {at + "/1", "sigma " + FormatNumber(d.b) + " is so large that draws mean + sigma·z " +
                        "(|z| up to " + FormatNumber(kMaxStandardNormalDraw) +
                        ") overflow to ±inf, which are not numbers a scenario can hold; with "
                        "mean " +
                        FormatNumber(d.a) + ", sigma must be at most " +
                        FormatNumber((kLargest - std::abs(d.a)) / kMaxStandardNormalDraw)});
    return std::nullopt;
  }
  return d;
}

void PlanRandom(const json& random, SweepPlan& plan) {
  if (!random.is_object()) {
    plan.errors.push_back({"/random",
                           "must be an object {\"count\", \"seed\", PARAMETER: "
                           "{\"uniform\": [a, b]} | {\"normal\": [mean, sigma]}}"});
    return;
  }
  const auto count = random.find("count");
  if (count == random.end()) {
    plan.errors.push_back({"/random/count", "is required: how many points to draw"});
  } else if (!count->is_number_integer() || count->get<long long>() < 1 ||
             static_cast<unsigned long long>(count->get<long long>()) > plan.limits.max_points) {
    plan.errors.push_back({"/random/count", "must be an integer in [1, " +
                                                std::to_string(plan.limits.max_points) + "], got " +
                                                count->dump()});
  } else {
    plan.count = count->get<std::size_t>();
  }
  const auto seed = random.find("seed");
  if (seed == random.end()) {
    plan.errors.push_back({"/random/seed", "is required: the same seed draws the same points"});
  } else if (!seed->is_number_unsigned()) {
    plan.errors.push_back({"/random/seed", "must be an integer >= 0, got " + Describe(*seed)});
  } else {
    plan.seed = seed->get<std::uint64_t>();
  }
  for (const auto& [key, value] : random.items()) {
    if (key != "count" && key != "seed" && !IsSweepParameter(key)) {
      plan.errors.push_back(
          {"/random/" + ParameterToken(key),
           "unknown parameter '" + key + "'; valid: count, seed, " + ParameterList()});
    }
  }
  for (const std::string& key : CanonicalParameters(random)) {
    const std::string path = "/random/" + ParameterToken(key);
    if (!CheckPointer(key, path, plan.errors)) continue;
    if (auto d = ReadDistribution(random[key], path, plan.errors)) {
      plan.distributions.emplace_back(key, *d);
    }
  }
  if (plan.distributions.empty() && plan.errors.empty()) {
    plan.errors.push_back({"/random", "names no parameter to draw; valid: " + ParameterList()});
  }
  if (!plan.errors.empty()) plan.count = 0;
}

}  // namespace

bool IsPointerParameter(std::string_view key) { return key.starts_with('/'); }

std::string ParameterToken(std::string_view key) {
  std::string token;
  for (char c : key) {
    if (c == '~') {
      token += "~0";
    } else if (c == '/') {
      token += "~1";
    } else {
      token += c;
    }
  }
  return token;
}

bool IsSweepParameter(std::string_view key) {
  for (std::string_view p : kSweepParameters) {
    if (key == p) return true;
  }
  return IsPointerParameter(key);
}

std::vector<std::string> CanonicalParameters(const json& object) {
  std::vector<std::string> keys;
  if (!object.is_object()) return keys;
  for (std::string_view p : kSweepParameters) {
    if (object.contains(p)) keys.emplace_back(p);
  }
  // An object's keys iterate in std::string order, which is the pointers' lexicographic order.
  for (const auto& [key, value] : object.items()) {
    if (IsPointerParameter(key)) keys.push_back(key);
  }
  return keys;
}

bool IsSweep(const json& doc) {
  return doc.is_object() && doc.contains("kind") && doc["kind"] == "sweep";
}

SweepPlan PlanSweepOf(const json& scenario, const json& definition, const SweepLimits& limits,
                      const std::string& base_path) {
  SweepPlan plan;
  plan.limits = limits;
  if (!scenario.is_object()) {
    plan.errors.push_back({base_path, "must be a scenario object, got " + Describe(scenario)});
    return plan;
  }
  if (IsSweep(scenario)) {
    plan.errors.push_back({base_path, "is itself a sweep; a sweep's scenario must be a scenario"});
    return plan;
  }
  // The base once, with the caller's limits: a point cannot add robots or frames to it.
  ParseResult parsed = ParseScenario(scenario, limits.scenario);
  if (!parsed.scenario) {
    for (ValidationError& e : parsed.errors) plan.errors.push_back({base_path + e.path, e.message});
    return plan;
  }
  plan.name = parsed.scenario->name;
  plan.followers = parsed.scenario->followers();
  const json* initial = scenario.contains("robots") ? &scenario["robots"] : nullptr;
  const bool explicit_initial = initial && initial->is_object() && initial->contains("initial") &&
                                (*initial)["initial"].is_array();
  // A generated start (robots from a generator) is written out so that points can move robots.
  plan.base = explicit_initial ? scenario : ScenarioToJson(*parsed.scenario);
  plan.base_bytes = plan.base.dump().size();

  const int given = static_cast<int>(definition.contains("points")) +
                    static_cast<int>(definition.contains("grid")) +
                    static_cast<int>(definition.contains("random")) +
                    static_cast<int>(definition.contains("optimize"));
  if (given != 1) {
    plan.errors.push_back({given == 0 ? "/points" : "",
                           given == 0 ? "a sweep needs \"points\": [{\"alpha\": …}, …], "
                                        "\"grid\": {\"alpha\": […]}, \"random\": {\"count\", "
                                        "\"seed\", …} or \"optimize\": {\"parameters\", "
                                        "\"objective\", …}"
                                      : "give one of \"points\", \"grid\", \"random\" and "
                                        "\"optimize\", not several"});
    return plan;
  }
  if (definition.contains("optimize")) {
    plan.kind = SweepKind::kOptimize;
    plan.optimize = ReadOptimize(definition["optimize"], limits.max_points, plan.errors);
    if (plan.optimize) plan.count = plan.optimize->budget;
    return plan;
  }
  if (definition.contains("points")) {
    plan.kind = SweepKind::kPoints;
    plan.points = definition["points"];
    if (!plan.points.is_array() || plan.points.empty()) {
      plan.errors.push_back({"/points", "must be a non-empty array of parameter objects"});
    } else if (plan.points.size() > limits.max_points) {
      plan.errors.push_back({"/points", "has " + std::to_string(plan.points.size()) +
                                            " points, the limit is " +
                                            std::to_string(limits.max_points)});
    } else {
      plan.count = plan.points.size();
    }
  } else if (definition.contains("grid")) {
    plan.kind = SweepKind::kGrid;
    PlanGrid(definition["grid"], plan);
  } else {
    plan.kind = SweepKind::kRandom;
    PlanRandom(definition["random"], plan);
  }
  return plan;
}

SweepPlan PlanSweep(const json& sweep, const ScenarioResolver& resolve, const SweepLimits& limits) {
  SweepPlan failed;
  if (!sweep.is_object()) {
    failed.errors.push_back({"", "a sweep must be an object, got " + Describe(sweep)});
    return failed;
  }
  for (const auto& [key, value] : sweep.items()) {
    static const std::array<std::string_view, 10> kKeys = {
        "kind",   "name", "title",  "description", "scenario",
        "points", "grid", "random", "optimize",    "executor"};
    bool known = false;
    for (std::string_view k : kKeys) known = known || key == k;
    if (!known) {
      failed.errors.push_back({"/" + key,
                               "unknown key; valid: kind, name, title, description, "
                               "scenario, points, grid, random, optimize, executor"});
    }
  }
  if (!failed.errors.empty()) return failed;
  const json* scenario = sweep.contains("scenario") ? &sweep["scenario"] : nullptr;
  std::optional<json> resolved;
  if (scenario && scenario->is_string()) {
    resolved = resolve(scenario->get<std::string>());
    if (!resolved) {
      failed.errors.push_back(
          {"/scenario", "no scenario named " + detail::Quote(scenario->get<std::string>())});
      return failed;
    }
    scenario = &*resolved;
  }
  if (!scenario || !scenario->is_object()) {
    failed.errors.push_back({"/scenario", "must be a scenario name or a scenario object"});
    return failed;
  }
  SweepPlan plan = PlanSweepOf(*scenario, sweep, limits, "/scenario");
  if (sweep.contains("name") && sweep["name"].is_string()) plan.name = sweep["name"];
  return plan;
}

json ExpandedSweepDocument(const SweepPlan& plan, const std::vector<json>& params) {
  return {
      {"kind", "sweep"}, {"name", plan.name}, {"scenario", plan.base}, {"points", json(params)}};
}

}  // namespace guk
