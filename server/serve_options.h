#pragma once

// `guk serve` options (DESIGN §4): where to listen, the database, the web root, the worker
// pool and every limit, each with the default DESIGN gives.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/scenario.h"

namespace guk {

struct ServeOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;  // 0: an ephemeral port, printed
  std::string db = "./data/guk.db";
  std::string web = "./web";
  int workers = 0;           // simulation threads; 0: one per core
  int io_threads = 2;        // Beast's I/O threads
  int blocking_threads = 4;  // API handlers: SQLite reads, parsing, validation
  std::size_t max_queued = 64;
  std::size_t max_body = std::size_t{16} << 20;
  std::size_t max_header = 8 << 10;
  int max_json_depth = 64;
  ScenarioLimits limits;  // expressions (4096 characters, nesting 64), robots, robot-frames
  std::size_t max_ws_message = 64 << 10;
  std::size_t max_sample_rows = 50'000'000;
  // Storage quotas (issue 8 item 7), in bytes; 0: none. A run whose frames could exceed either
  // is refused with 507 before it starts; the database file never grows past max_db_bytes.
  std::int64_t max_run_bytes = 0;
  std::int64_t max_db_bytes = 0;
  std::chrono::milliseconds request_timeout{15000};  // a whole request must arrive in this
  std::chrono::milliseconds idle_timeout{60000};     // keep-alive and WebSocket idle
};

// Parses `guk serve` arguments; nullopt with a message on stderr when they are wrong.
std::optional<ServeOptions> ParseServeArgs(const std::vector<std::string>& args);

extern const char* const kServeUsage;

}  // namespace guk
