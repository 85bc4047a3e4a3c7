#include "server/http/request_checks.h"

#include <iterator>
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
  // Two Hosts name two servers: the checks would read one and a proxy might route by the other.
  if (const auto hosts = header.equal_range(bhttp::field::host);
      std::distance(hosts.first, hosts.second) > 1) {
    return HeaderRefusal{400, "bad_request",
                         "the request has " +
                             std::to_string(std::distance(hosts.first, hosts.second)) +
                             " Host headers; it names one server, in one Host header (RFC 9112 "
                             "§3.2)"};
  }
  return std::nullopt;
}

}  // namespace guk::http
