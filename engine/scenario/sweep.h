#pragma once

// Sweeps (DESIGN §5, README "Sweeps"): a base scenario and the points it is run at, given as
//   "points": [{"alpha": 2, "beta": 1}, …]                        an explicit list,
//   "grid":   {"alpha": [1, 2, 4], "beta": [0.5, 1]}               the cartesian product,
//   "random": {"count": 1000, "seed": 7,
//              "initial.position": {"uniform": [-1, 1]}}            a Monte Carlo study,
//   "optimize": {"parameters": {"alpha": [0.5, 12]}, "objective", …}  an optimisation
//                                   (sweep_optimize.h; its points are chosen as it runs).
// Parameters, in the canonical order that fixes both the grid's order (the first one varies
// slowest) and the order of the random draws: alpha, beta, gamma1, gamma2 (the gains),
// initial.position (every follower's x and y displaced), initial.theta (θ displaced) and
// initial.speed (the speed along the heading displaced), then JSON pointers into the scenario
// ("/formation/params/w", "/region/outer/x/1": the value there replaced) in lexicographic order.
// An expanded point is an ordinary scenario document.
//
// A sweep is planned before it is expanded: the base scenario is parsed once with the caller's
// limits and the number of points is known (and bounded) before any point exists, so a caller
// can refuse a sweep before it costs memory.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario/sweep_optimize.h"
#include "engine/scenario/sweep_random.h"
#include "engine/scenario_config.h"

namespace guk {

bool IsSweep(const nlohmann::json& doc);

inline constexpr std::array<std::string_view, 7> kSweepParameters = {
    "alpha", "beta", "gamma1", "gamma2", "initial.position", "initial.theta", "initial.speed"};

// A parameter named by a JSON pointer into the scenario (it starts with '/').
bool IsPointerParameter(std::string_view key);
// A parameter as one token of an error's path (RFC 6901: '~' as ~0, '/' as ~1), so that
// /grid/~1formation~1params~1w/1 is value 1 of the grid's "/formation/params/w".
std::string ParameterToken(std::string_view key);
// One of kSweepParameters or a pointer.
bool IsSweepParameter(std::string_view key);
// The parameter keys of an object (a grid, a random study, a point) in the canonical order:
// kSweepParameters' names in their order, then pointers lexicographically; other keys left out.
std::vector<std::string> CanonicalParameters(const nlohmann::json& object);

struct SweepLimits {
  ScenarioLimits scenario;          // applied to the base scenario and to every point
  std::size_t max_points = 100000;  // a grid's product or a random count beyond this is refused
};

enum class SweepKind { kPoints, kGrid, kRandom, kOptimize };

// A checked sweep definition, cheap to hold: no point is expanded yet.
struct SweepPlan {
  std::string name = "sweep";
  SweepKind kind = SweepKind::kPoints;
  nlohmann::json base;         // the base scenario document, robots.initial as an explicit list
  std::size_t base_bytes = 0;  // its size as JSON text
  int followers = 0;
  std::size_t count = 0;  // number of points (kOptimize: at most, its budget)
  nlohmann::json points;  // kPoints: the list as given
  std::vector<std::pair<std::string, std::vector<nlohmann::json>>> grid;     // canonical order
  std::vector<std::pair<std::string, ParameterDistribution>> distributions;  // canonical order
  std::uint64_t seed = 0;
  std::optional<OptimizeSpec> optimize;  // kOptimize
  SweepLimits limits;
  std::vector<ValidationError> errors;  // the plan is usable when this is empty
};

// Looks up a scenario document by name (a preset, or a file for the CLI).
using ScenarioResolver = std::function<std::optional<nlohmann::json>(const std::string&)>;

// A sweep document {"kind": "sweep", "scenario": NAME | {…}, "points" | "grid" | "random" |
// "optimize"}.
SweepPlan PlanSweep(const nlohmann::json& sweep, const ScenarioResolver& resolve,
                    const SweepLimits& limits = {});
// A base scenario given apart (the API's {"scenario_id": 3, "grid": {…}}): the definition is an
// object holding exactly one of points, grid, random, optimize. Errors about the base start with
// base_path.
SweepPlan PlanSweepOf(const nlohmann::json& scenario, const nlohmann::json& definition,
                      const SweepLimits& limits = {}, const std::string& base_path = "/scenario");

// The parameter values of every point, in point order: gains as numbers; in a grid, initial.*
// as one number for every follower; in a random study, initial.position as [[dx, dy], …] and
// initial.theta / initial.speed as [d, …], one entry per follower. An optimisation has none
// before it runs (an empty list; point k an empty object).
std::vector<nlohmann::json> PointParameters(const SweepPlan& plan);
nlohmann::json PointParameters(const SweepPlan& plan, std::size_t k);

struct SweepPoint {
  std::size_t index = 0;
  std::string label;        // "alpha=2,beta=1", or "point 7" when a value is a list
  nlohmann::json params;    // as PointParameters gives them
  nlohmann::json document;  // the ordinary scenario document of the point
  Scenario scenario;
};

struct PointResult {
  std::optional<SweepPoint> point;
  std::vector<ValidationError> errors;  // into the sweep: /points/K/alpha, /grid/alpha/2, …
};

// Point k with its parameters applied to the base, parsed with the plan's limits.
PointResult MakePoint(const SweepPlan& plan, std::size_t k, const nlohmann::json& params);

struct SweepExpansion {
  std::string name;
  std::vector<SweepPoint> points;
  std::vector<ValidationError> errors;  // the same error at the same path is listed once
};

// Every point (for the CLI and the local executor, after they bounded plan.count).
SweepExpansion ExpandSweep(const SweepPlan& plan);
SweepExpansion ExpandSweep(const nlohmann::json& sweep, const ScenarioResolver& resolve,
                           const SweepLimits& limits = {});

// Checks every point without keeping them (memory for one point at a time); the first errors.
std::vector<ValidationError> CheckEveryPoint(const SweepPlan& plan,
                                             const std::vector<nlohmann::json>& params);

// The sweep with its points written out: {"kind": "sweep", "name", "scenario": {base},
// "points": [params…]}. It expands to the same points as the plan (what Slurm tasks run).
nlohmann::json ExpandedSweepDocument(const SweepPlan& plan,
                                     const std::vector<nlohmann::json>& params);

}  // namespace guk
