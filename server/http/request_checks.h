#pragma once

// Checks of a request header before its body is read: framing that the parser
// would get wrong, so that a body could be read as a second request behind a proxy (request
// smuggling), and what HTTP/1.1 requires of every request.

#include <optional>
#include <string>

#include "server/http/beast.h"

namespace guk::http {

struct HeaderRefusal {
  int status;  // 400 or 501
  std::string code;
  std::string message;
};

// nullopt when the header may be answered. Refused: a Transfer-Encoding other than exactly
// `chunked` (501 for a coding we do not decode, such as gzip; 400 for `chunked` twice or not
// last), an HTTP/1.1 request without a Host header and any request with more than one (400,
// RFC 9112 §3.2).
std::optional<HeaderRefusal> CheckRequestHeader(const bhttp::header<true, bhttp::fields>& header);

}  // namespace guk::http
