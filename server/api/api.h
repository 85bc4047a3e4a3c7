#pragma once

// The REST API of DESIGN §4/§5 under /api. Handle() runs on the blocking pool, never on an I/O
// thread: handlers read SQLite through a connection of their own thread and write through the
// StoreWriter.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "engine/scenario.h"
#include "server/api/api_types.h"
#include "server/runs/run_manager.h"
#include "server/storage/writer.h"

namespace guk::api {

struct ApiContext {
  std::string db_path;
  storage::StoreWriter* writer = nullptr;
  runs::RunManager* manager = nullptr;
  ScenarioLimits limits;
  int max_json_depth = 64;
  std::size_t max_sample_rows = 50'000'000;  // rows (frames × robots) in one samples answer
  std::int64_t max_run_bytes = 0;            // --max-run-bytes; 0: none
  std::int64_t max_db_bytes = 0;             // --max-db-bytes; 0: none
};

// What a WebSocket viewer starts with: its `hello`, and either the run to follow or its `end`.
struct StreamStart {
  runs::Message hello;
  std::shared_ptr<runs::ActiveRun> active;  // null when the run has finished
  runs::Message end;                        // when it has finished
};

class Api {
 public:
  explicit Api(ApiContext context) : context_(std::move(context)) {}

  ApiResponse Handle(const ApiRequest& request) const;
  // The stream of a run; nullopt when there is no such run.
  std::optional<StreamStart> PrepareStream(std::int64_t run_id, int fps) const;

  const ApiContext& context() const { return context_; }

 private:
  ApiContext context_;
};

}  // namespace guk::api
