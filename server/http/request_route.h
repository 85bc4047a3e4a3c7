#pragma once

// What a whole request is answered with, apart from the connection that read it (so that the fuzz
// target, tests/fuzz/fuzz_http.cc, reaches the same handlers): the API under /api, the web root's
// files with GET elsewhere, 405 for any other method on a file; and the Beast response of an
// answer.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "server/api/api.h"
#include "server/api/api_types.h"
#include "server/http/beast.h"
#include "server/http/static_files.h"

namespace guk::http {

using Request = bhttp::request<bhttp::string_body>;
using Response = bhttp::response<bhttp::string_body>;

// "/api", "/api/…" and "/api?…".
bool IsApiTarget(std::string_view target);

// The answer to `method` (HEAD already made GET) on `target`. Runs API handlers: call it on the
// blocking pool, never on an I/O thread.
api::ApiResponse Route(const api::Api& api, const StaticFiles& files, const std::string& method,
                       const std::string& target, std::string body);

// The run whose frames a WebSocket upgrade of `target` asks for: the route table's
// /api/runs/{id}/stream with a valid id; nullopt for any other target.
std::optional<std::int64_t> StreamRunId(const api::Target& target);

// The Beast response of a ready answer (`head`: its headers alone, with the body's length).
Response ToResponse(api::Ready&& answer, unsigned version, bool keep_alive, bool head);
// The same for an answer known to be ready (an error made here): std::bad_variant_access if not.
Response ToResponse(api::ApiResponse&& answer, unsigned version, bool keep_alive, bool head);
// The status line and headers of an answer, without a body.
Response ToHeader(const api::Head& head, unsigned version, bool keep_alive);

}  // namespace guk::http
