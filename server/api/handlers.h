#pragma once

// The handlers behind the routes of api.cc, one file per resource.

#include "server/api/api_common.h"

namespace guk::api {

// api_misc.cc
ApiResponse Health(const Call& call);
ApiResponse ListPresetsHandler(const Call& call);
ApiResponse GetPreset(const Call& call);
ApiResponse ValidateScenario(const Call& call);

// api_scenarios.cc
ApiResponse CreateScenario(const Call& call);
ApiResponse ListScenarios(const Call& call);
ApiResponse GetScenario(const Call& call);

// api_runs.cc
ApiResponse CreateRun(const Call& call);
ApiResponse ListRuns(const Call& call);
ApiResponse GetRun(const Call& call);
ApiResponse DeleteRun(const Call& call);
ApiResponse ControlRun(const Call& call);

// api_samples.cc
ApiResponse GetSamples(const Call& call);
ApiResponse GetEvents(const Call& call);

// api_trajectory.cc
ApiResponse ScenarioTrajectory(const Call& call);

// api_sweeps.cc
ApiResponse CreateSweep(const Call& call);
ApiResponse ListSweeps(const Call& call);
ApiResponse GetSweep(const Call& call);
ApiResponse GetSweepSummary(const Call& call);
ApiResponse CancelSweep(const Call& call);

// api_metrics.cc
ApiResponse GetMetrics(const Call& call);

// api_openapi.cc
ApiResponse GetOpenApi(const Call& call);

}  // namespace guk::api
