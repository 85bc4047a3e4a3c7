#pragma once

// What the handlers share: the matched call, the thread's reading connection, request bodies,
// where a run's scenario comes from, and the run object of GET /api/runs/ID.

#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/api/api.h"
#include "server/storage/store.h"

namespace guk::api {

struct Call {
  const ApiContext& context;
  const ApiRequest& request;
  const Target& target;
  std::vector<std::string> captures;  // the :id / :name parts of the route
};

// This thread's read connection to the database (one per pool thread, opened on first use).
storage::Store& Reader(const ApiContext& context);

// The body as JSON (depth-limited, errors with line and column), or the error answer.
std::variant<nlohmann::json, ApiResponse> ParseBody(const Call& call);

// A positive integer id, or nullopt.
std::optional<std::int64_t> ParseId(const std::string& text);

// A scenario document given as {"scenario": {…}}, {"scenario": "PRESET"}, {"preset": NAME} or
// {"scenario_id": ID}; `base` is where its own JSON pointers start in the request body.
struct ScenarioSource {
  nlohmann::json document;
  std::optional<std::int64_t> scenario_id;
  std::string base;
};
std::variant<ScenarioSource, ApiResponse> ReadScenarioSource(const Call& call,
                                                             const nlohmann::json& body);

// 400 invalid_scenario: the first error's path and message, and all of them in "errors".
ApiResponse InvalidScenario(const std::vector<ValidationError>& errors, const std::string& base);

// The run object of DESIGN §5, with what the manager knows of it while it is active.
nlohmann::json RunJson(const storage::RunRow& row, bool with_scenario, const ApiContext& context);

// JSON text from the database (summary, scenario, params), null when absent or unreadable.
nlohmann::json ParseStored(const std::optional<std::string>& text);

ApiResponse NoRun(std::int64_t id);

// A database failure as a clean answer, without SQLite's SQL text: 507 insufficient_storage
// when it is full, else 503 storage_error.
ApiResponse StorageError(const storage::DbError& error);

// The answer to a failed write or task: a DbError as StorageError, anything else 500
// internal_error with its message (as Api::Handle answers an exception of a handler).
ApiResponse Failure(std::exception_ptr error);

// 507 insufficient_storage when a run of `bytes` (an upper bound of its frames) would not fit
// --max-run-bytes, --max-db-bytes or the free space of the database's disk; checked before the
// run is created. `path` is where the scenario is in the request.
std::optional<ApiResponse> CheckStorageRoom(const ApiContext& context, std::int64_t bytes,
                                            const std::string& path);

// The bytes a run's frames take at most: frames (t_end / dt_out + 1) × robots × 14 doubles,
// plus the per-frame row overhead.
std::int64_t EstimatedRunBytes(const Scenario& scenario);

}  // namespace guk::api
