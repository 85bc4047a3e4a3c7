#pragma once

// The server's log on stderr: one line per answered request (time, request id, method, path,
// status, bytes, duration) and one per run state change, as text or as JSON lines
// (--log-format json). Each request also moves the counters of metrics.h.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "server/api/api_types.h"
#include "server/serve_options.h"

namespace guk::log {

void SetFormat(LogFormat format);
// Off until the server starts: the CLI's run and validate write no log.
void Enable(bool on);

// Gives the answer its X-Request-Id, counts it and logs it: now, or when the last part of a
// streamed body is written (with the bytes sent). `started` is when the request was read.
api::ApiResponse ObserveRequest(std::string_view method, std::string_view target,
                                api::ApiResponse answer,
                                std::chrono::steady_clock::time_point started);

// One line for a run that changed state (queued → running → completed, …).
void RunStatus(std::int64_t run_id, std::string_view status, double t);

// Any other server message ("listening on …") in the same format.
void Message(std::string_view text);

// The target with the value of every token parameter masked, for logs: a key that decodes to
// `token` (token=, tok%65n=), as the access check reads it.
std::string Redact(std::string_view target);

}  // namespace guk::log
