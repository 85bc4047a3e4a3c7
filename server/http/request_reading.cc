#include "server/http/request_reading.h"

#include <string>

namespace guk::http {

std::size_t BufferLimit(const ServeOptions& options) { return options.max_header + (16 << 10); }

void RequestLimits::Start(std::optional<RequestParser>& parser) {
  parser.emplace();
  parser->header_limit(static_cast<std::uint32_t>(options_.max_header));
  parser->body_limit(options_.max_body);
  chunk_extension_bytes_ = 0;
  parser->on_chunk_header(*this);
}

void RequestLimits::operator()(std::uint64_t, beast::string_view extensions,
                               beast::error_code& ec) {
  chunk_extension_bytes_ += extensions.size();
  if (chunk_extension_bytes_ > kMaxChunkExtensionBytes) ec = bhttp::error::bad_chunk_extension;
}

std::optional<HeaderRefusal> ReadRefusal(const beast::error_code& ec, const ServeOptions& options,
                                         std::size_t buffer_limit) {
  if (ec == bhttp::error::body_limit) {
    return HeaderRefusal{
        413, "payload_too_large",
        "the request body is larger than " + std::to_string(options.max_body) + " bytes"};
  }
  if (ec == bhttp::error::header_limit) {
    return HeaderRefusal{
        431, "header_too_large",
        "the request header is larger than " + std::to_string(options.max_header) + " bytes"};
  }
  if (ec == bhttp::error::buffer_overflow) {
    return HeaderRefusal{400, "bad_request",
                         "a chunk header or the trailer of the request is larger than " +
                             std::to_string(buffer_limit) + " bytes"};
  }
  if (ec == bhttp::error::bad_chunk_extension) {
    return HeaderRefusal{400, "bad_request",
                         "malformed chunk extension, or more than " +
                             std::to_string(kMaxChunkExtensionBytes) +
                             " bytes of them in one request"};
  }
  if (ec != bhttp::error::end_of_stream &&
      ec.category() == bhttp::make_error_code(bhttp::error::bad_target).category()) {
    return HeaderRefusal{400, "bad_request", "malformed HTTP request: " + ec.message()};
  }
  return std::nullopt;
}

}  // namespace guk::http
