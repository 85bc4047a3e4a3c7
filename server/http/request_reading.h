#pragma once

// How the server reads a request (DESIGN §4), apart from the socket so that the fuzz target
// (tests/fuzz/fuzz_http.cc) reads bytes exactly as a connection does: a fresh parser per request
// with the header and body limits of the options, a budget for chunk extensions, a bounded
// buffer, and the answer each read error gets.

#include <cstddef>
#include <cstdint>
#include <optional>

#include "server/http/beast.h"
#include "server/http/request_checks.h"
#include "server/serve_options.h"

namespace guk::http {

using RequestParser = bhttp::request_parser<bhttp::string_body>;

// Chunk extensions are not used by any client of ours; a few are tolerated, a flood is not.
inline constexpr std::size_t kMaxChunkExtensionBytes = 1024;

// A connection's buffer: room for a whole header plus one chunk header or trailer line of a
// sensible size, so neither can grow a connection's memory without end.
std::size_t BufferLimit(const ServeOptions& options);

// The limits every request of a connection is read with. The parser keeps a reference to its
// chunk callback, so this object must outlive the parsers it starts.
class RequestLimits {
 public:
  explicit RequestLimits(const ServeOptions& options) : options_(options) {}
  RequestLimits(const RequestLimits&) = delete;
  RequestLimits& operator=(const RequestLimits&) = delete;

  // A fresh parser in `parser` with the limits; the chunk-extension count starts over.
  void Start(std::optional<RequestParser>& parser);

  // Beast's chunk-header callback: counts the extensions of the request being read.
  void operator()(std::uint64_t size, beast::string_view extensions, beast::error_code& ec);

 private:
  const ServeOptions& options_;
  std::size_t chunk_extension_bytes_ = 0;
};

// The 4xx that answers a failed read (413, 431, 400), or nullopt for an error that only closes
// the connection (end of stream, a timeout, a socket error).
std::optional<HeaderRefusal> ReadRefusal(const beast::error_code& ec, const ServeOptions& options,
                                         std::size_t buffer_limit);

}  // namespace guk::http
