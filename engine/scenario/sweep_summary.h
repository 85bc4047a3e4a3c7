#pragma once

// The summary table of a sweep (GET /api/sweeps/ID/summary, `guk run SWEEP --out DIR` writes it
// as DIR/summary.csv): one row per point with its parameters, run, status and the figures of
// its summary.json. The local and the Slurm executor fill it the same way.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace guk {

struct SweepSummaryRow {
  std::size_t point = 0;
  nlohmann::json params;            // the point's parameter values
  std::optional<std::int64_t> run;  // the stored run (none in the CLI, or before an import)
  std::string status;               // a run status, or pending / running / failed for Slurm
  nlohmann::json summary;           // summary.json of the run; null while there is none
  // An optimisation's evaluation, OptimizeRowJson; null in other studies.
  nlohmann::json optimize = nullptr;
};

// {"start", "objective", "feasible", "incumbent"}: the columns an optimisation's table has after
// status (incumbent: the best feasible point so far, this one included; null before one).
nlohmann::json OptimizeRowJson(int start, double objective, bool feasible,
                               const nlohmann::json& incumbent);

// The figure columns after point, the parameters, run and status.
inline constexpr const char* kSweepFigureColumns[] = {"final_e_norm_total",
                                                      "max_e_norm_total",
                                                      "settling_time",
                                                      "min_boundary_distance",
                                                      "breach_t",
                                                      "breach_robot",
                                                      "region_active_frames",
                                                      "max_abs_uce",
                                                      "max_abs_uci",
                                                      "steps",
                                                      "wall_s"};

// The parameter names the rows use, in the sweep's canonical order (names, then pointers).
std::vector<std::string> SweepParameterNames(const std::vector<SweepSummaryRow>& rows);

// Header "point,alpha,beta,run,status,final_e_norm_total,…" (an optimisation's with start,
// objective, feasible, incumbent after status) and one line per row; numbers in
// shortest round-trip form, a list value as its JSON text in quotes, a missing value empty.
std::string SweepSummaryCsv(const std::vector<SweepSummaryRow>& rows);

// {"parameters": [names], "columns": [all column names], "rows": [{"point", "params", "run",
//  "status", figures…}], "counts": {status: n}, "finished", "inside", "inside_fraction"}:
// inside counts finished points whose robots never left the outer box.
nlohmann::json SweepSummaryJson(const std::vector<SweepSummaryRow>& rows);

}  // namespace guk
