#pragma once

// An optimisation study (docs/sweeps.md, "Optimisation"): the sweep's "optimize" key,
//   {"parameters": {"alpha": [0.5, 12], "/formation/params/w": [0.2, 1]},
//    "objective": "settling_time + 0.2*max_abs_uce",
//    "constraints": ["min_boundary_distance >= 0.2"],
//    "algorithm": "cobyla", "budget": 150, "starts": 4, "seed": 1, "tolerance": 1e-4}
// The objective and each side of a constraint are expressions (engine/expr) over the figures of
// a run's summary, the sweep table's columns (kSweepFigureColumns). This file reads and checks
// the definition and turns a run's summary into what the optimiser minimises; NLopt drives the
// search (server/sweeps/optimizer.h).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario_config.h"

namespace guk {

// NLopt's derivative-free algorithms a study may name: local ones, then global ones.
inline constexpr const char* kOptimizeAlgorithms[] = {"cobyla", "bobyqa", "neldermead",
                                                      "sbplx",  "isres",  "crs2"};

struct OptimizeParameter {
  std::string key;  // a gain (alpha, beta, gamma1, gamma2) or a JSON pointer into the scenario
  double lower = 0;
  double upper = 0;
};

// "LHS >= RHS" or "LHS <= RHS": feasible when margin = RHS − LHS (or LHS − RHS) is ≤ 0.
struct OptimizeConstraint {
  std::string lhs;
  std::string rhs;
  bool at_least = true;  // LHS >= RHS
  std::string path;      // /optimize/constraints/K
};

struct OptimizeSpec {
  std::vector<OptimizeParameter> parameters;  // in the sweep's canonical order
  std::string objective;
  std::vector<OptimizeConstraint> constraints;
  std::string algorithm = "cobyla";
  std::size_t budget = 100;  // evaluations over all starts
  int starts = 1;
  std::uint64_t seed = 0;
  double tolerance =
      1e-4;  // relative change of the parameters (NLopt's xtol_rel) that ends a start
};

// The definition checked; errors at /optimize/… (expressions with their column).
std::optional<OptimizeSpec> ReadOptimize(const nlohmann::json& optimize, std::size_t max_points,
                                         std::vector<ValidationError>& errors);

// What one evaluated run gives the optimiser.
struct OptimizeFigures {
  bool completed = false;       // the run completed without a breach of the region
  double objective = 0;         // NaN when it cannot be computed (a figure the run lacks)
  std::vector<double> margins;  // one per constraint, feasible when ≤ 0; NaN as objective
  bool feasible = false;        // completed, a finite objective and every margin ≤ 0
};

// From a run's summary.json (its status, breach and figures).
OptimizeFigures EvaluateFigures(const OptimizeSpec& spec, const nlohmann::json& summary);

// The start points in [lower, upper]: start 0 the middle of the box, the others drawn
// uniformly with SweepRandom(seed), parameter by parameter in order.
std::vector<std::vector<double>> StartPoints(const OptimizeSpec& spec);

// A point's parameters as a sweep point: {key: value, …}.
nlohmann::json OptimizePointParameters(const OptimizeSpec& spec, const std::vector<double>& x);

}  // namespace guk
