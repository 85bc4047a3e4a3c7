#pragma once

// What every session of one server shares (Beast chat-multi's shared_state): the options, the
// API, the web root and the blocking pool where API handlers run, off the I/O threads.

#include <chrono>
#include <memory>

#include "server/api/api.h"
#include "server/http/beast.h"
#include "server/http/static_files.h"
#include "server/serve_options.h"

namespace guk::http {

struct SharedState {
  SharedState(const ServeOptions& options, const api::Api& api, net::thread_pool& pool)
      : options(options), api(api), files(options.web), pool(pool) {}

  const ServeOptions& options;
  const api::Api& api;
  const StaticFiles files;
  net::thread_pool& pool;
  // A deferred answer (one that waits for a worker or the writer) not given within this is
  // answered 503 not_answered, and the late one is dropped: a writer that never completes
  // cannot hang the connection. Longer than a frame may compute (--max-frame-seconds, 60 s),
  // which a live run's command waits for.
  std::chrono::milliseconds deferred_answer_timeout{std::chrono::minutes(2)};
};

}  // namespace guk::http
