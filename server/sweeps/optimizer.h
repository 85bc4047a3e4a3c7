#pragma once

// An optimisation study run by NLopt (engine/scenario/sweep_optimize.h): each start is one
// NLopt search on a thread of its own, in the unit box [0, 1]ⁿ mapped onto the parameters'
// bounds; the starts ask for their evaluations in rounds, one point per start still searching,
// and the caller runs each round's points side by side. Points are numbered round by round in
// start order, so the same definition gives the same points in the same order.
//
// Constraints reach NLopt as inequality constraints: natively for cobyla and isres, through
// NLopt's augmented Lagrangian (AUGLAG, the named algorithm as its subsidiary) for the others.
// A run that failed or breached the region is infeasible: it adds the constraint
// "completed without a breach" (margin −1 or +1), and an objective it cannot give is replaced,
// for NLopt only, by the start's worst objective so far plus one.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario/sweep_optimize.h"

namespace guk::sweeps {

struct OptimizeEvaluation {
  std::size_t point = 0;  // in the study's order
  int start = 0;
  std::vector<double> x;   // the parameters, in spec.parameters' order
  nlohmann::json params;   // {key: value}
  nlohmann::json summary;  // the run's summary.json; null when the point did not run
  OptimizeFigures figures;
  std::optional<std::size_t> incumbent;  // the best feasible point so far, this one included
};

struct OptimizeStart {
  std::vector<double> from;
  std::size_t evaluations = 0;
  std::string stop;  // "budget", "tolerance", "roundoff" or "error: …"
};

struct OptimizeOutcome {
  std::vector<OptimizeEvaluation> evaluations;
  std::vector<OptimizeStart> starts;
  std::optional<std::size_t> best;  // the best feasible point
  std::string stop;                 // "budget", "tolerance" or "no_feasible_point"
};

// Runs the points of one round (the first numbered `first`) and gives each one's summary.json
// in the same order (null for a point that could not run).
using RunRound = std::function<std::vector<nlohmann::json>(
    std::size_t first, const std::vector<nlohmann::json>& params)>;

OptimizeOutcome RunOptimization(const OptimizeSpec& spec, const RunRound& run_round);

// {"algorithm", "evaluations", "stop", "best": {"point", "params", "objective"} | null,
//  "starts": [{"from", "evaluations", "stop"}]}
nlohmann::json OptimizeOutcomeJson(const OptimizeSpec& spec, const OptimizeOutcome& outcome);

}  // namespace guk::sweeps
