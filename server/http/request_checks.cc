#include "server/http/request_checks.h"

#include <vector>

namespace guk::http {

std::optional<HeaderRefusal> CheckRequestHeader(const bhttp::header<true, bhttp::fields>& header) {
  // Every Transfer-Encoding field, in order, as one list of codings.
  std::vector<std::string> codings;
  const auto range = header.equal_range(bhttp::field::transfer_encoding);
  for (auto it = range.first; it != range.second; ++it) {
    const bhttp::token_list list{it->value()};
    for (const auto& coding : list) codings.emplace_back(coding);
    // An empty or unparseable value counts as a coding we do not know.
    if (list.begin() == list.end()) codings.emplace_back(it->value());
  }
  if (!codings.empty()) {
    std::size_t chunked = 0;
    for (const std::string& coding : codings) {
      if (beast::iequals(coding, "chunked")) {
        ++chunked;
        continue;
      }
      return HeaderRefusal{501, "not_implemented",
                           "Transfer-Encoding '" + coding +
                               "' is not supported; send the body as it is, with Content-Length "
                               "or Transfer-Encoding: chunked"};
    }
    if (chunked > 1) {
      return HeaderRefusal{400, "bad_request",
                           "Transfer-Encoding names chunked " + std::to_string(chunked) +
                               " times; a body is chunked once"};
    }
  }
  if (header.version() >= 11 && header.find(bhttp::field::host) == header.end()) {
    return HeaderRefusal{400, "bad_request", "an HTTP/1.1 request needs a Host header"};
  }
  return std::nullopt;
}

}  // namespace guk::http
