#include "server/http/access.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>

#include <boost/asio/ip/address.hpp>

namespace guk::http {

namespace {

std::string Lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

// "name:port", "[::1]:port", "::1" → the name or address alone, lower case, no final dot.
std::string HostName(std::string_view host) {
  host = Trim(host);
  if (host.starts_with('[')) {
    const std::size_t close = host.find(']');
    return Lower(host.substr(1, close == std::string_view::npos ? host.size() : close - 1));
  }
  if (const std::size_t colon = host.find(':');
      colon != std::string_view::npos && host.find(':', colon + 1) == std::string_view::npos) {
    host = host.substr(0, colon);
  }
  std::string out = Lower(host);
  if (out.ends_with('.')) out.pop_back();
  return out;
}

const std::string& MachineName() {
  static const std::string name = [] {
    std::array<char, 256> buffer{};
    if (gethostname(buffer.data(), buffer.size() - 1) != 0) return std::string();
    return Lower(buffer.data());
  }();
  return name;
}

bool Unsafe(std::string_view method) {
  return method != "GET" && method != "HEAD" && method != "OPTIONS";
}

std::string_view PathOf(std::string_view target) { return target.substr(0, target.find('?')); }

// ?token=… of a URL: a browser cannot set headers on a WebSocket or on a download link.
std::optional<std::string> QueryToken(std::string_view target) {
  const std::size_t question = target.find('?');
  if (question == std::string_view::npos) return std::nullopt;
  const api::Target parsed =
      api::ParseTarget(std::string(target.substr(question)).insert(0, 1, '/'));
  const auto it = parsed.query.find("token");
  if (!parsed.valid || it == parsed.query.end()) return std::nullopt;
  return it->second;
}

api::ApiResponse Refusal(int status, const std::string& code, const std::string& message) {
  return api::Error(status, code, message, "");
}

}  // namespace

AccessRequest ReadAccess(const bhttp::request_header<>& header) {
  const auto view = [](beast::string_view text) {
    return std::string_view(text.data(), text.size());
  };
  AccessRequest out;
  out.method = view(header.method_string());
  out.target = view(header.target());
  out.host = view(header[bhttp::field::host]);
  if (const auto it = header.find(bhttp::field::origin); it != header.end()) {
    out.origin = view(it->value());
  }
  out.authorization = view(header[bhttp::field::authorization]);
  out.content_type = view(header[bhttp::field::content_type]);
  out.upgrade = websocket::is_upgrade(header);
  const std::string_view length = view(header[bhttp::field::content_length]);
  out.has_body =
      (!length.empty() && length != "0") || !header[bhttp::field::transfer_encoding].empty();
  return out;
}

bool SameSecret(std::string_view given, std::string_view expected) {
  // Every byte of `expected` is looked at whatever `given` holds; no early exit.
  volatile unsigned char diff = given.size() == expected.size() ? 0 : 1;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const unsigned char g = k < given.size() ? static_cast<unsigned char>(given[k]) : 0;
    diff = diff | static_cast<unsigned char>(g ^ static_cast<unsigned char>(expected[k]));
  }
  return diff == 0;
}

bool HostAllowed(const ServeOptions& options, std::string_view host) {
  const std::string name = HostName(host);
  if (name.empty()) return false;
  boost::system::error_code ec;
  boost::asio::ip::make_address(name, ec);
  if (!ec) return true;
  if (name == "localhost" || name.ends_with(".localhost")) return true;
  if (name == HostName(options.host) || name == MachineName()) return true;
  for (const std::string& allowed_text : options.allowed_hosts) {
    const std::string allowed = Lower(Trim(allowed_text));
    if (allowed == "*" || allowed == name) return true;
    if (allowed.starts_with('.') && (name.ends_with(allowed) || name == allowed.substr(1))) {
      return true;
    }
  }
  return false;
}

std::optional<api::ApiResponse> CheckAccess(const ServeOptions& options,
                                            const AccessRequest& request) {
  // An HTTP/1.1 request without Host is the parser's business (400); with one it must be ours.
  if (!request.host.empty() && !HostAllowed(options, request.host)) {
    return Refusal(421, "host_not_allowed",
                   "Host '" + std::string(request.host) +
                       "' is not this server's name; start guk serve with --allowed-hosts " +
                       HostName(request.host) + " to accept it");
  }
  // A browser names the page that sent a request; a change or a WebSocket from another site's
  // page is refused (a script outside a browser sends no Origin).
  if (request.origin && (request.upgrade || Unsafe(request.method))) {
    const std::string_view origin = Trim(*request.origin);
    const std::size_t scheme = origin.find("://");
    const bool ours = scheme != std::string_view::npos &&
                      HostAllowed(options, origin.substr(scheme + 3, origin.find('/', scheme + 3) -
                                                                         (scheme + 3)));
    if (!ours) {
      return Refusal(403, "origin_not_allowed",
                     "requests from pages of Origin '" + std::string(origin) +
                         "' are refused; add its host to --allowed-hosts to accept them");
    }
  }
  if (!options.token.empty()) {
    const std::string_view path = PathOf(request.target);
    const bool api_read = path == "/api" || path.starts_with("/api/");
    const bool needs = request.upgrade || Unsafe(request.method) ||
                       (options.token_reads && api_read && path != "/api/health");
    if (needs) {
      std::optional<std::string> given;
      const std::string_view auth = Trim(request.authorization);
      if (auth.size() > 7 && Lower(auth.substr(0, 7)) == "bearer ") {
        given = std::string(Trim(auth.substr(7)));
      } else {
        given = QueryToken(request.target);
      }
      if (!given || !SameSecret(*given, options.token)) {
        api::ApiResponse out =
            Refusal(401, "unauthorized",
                    std::string(given ? "the token is wrong" : "this needs the server's token") +
                        ": send Authorization: Bearer TOKEN" +
                        (request.upgrade ? " (or ?token=TOKEN on a WebSocket URL)" : ""));
        out.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"guk\"");
        return out;
      }
    }
  }
  // Only a body can carry a forged form; an empty POST is the route's business (405, 400).
  if (request.has_body &&
      (request.method == "POST" || request.method == "PUT" || request.method == "PATCH")) {
    const std::string type =
        Lower(Trim(request.content_type.substr(0, request.content_type.find(';'))));
    if (type != "application/json") {
      return Refusal(415, "unsupported_media_type",
                     request.content_type.empty()
                         ? std::string("the body must be sent with Content-Type: application/json")
                         : "the body must be application/json, got Content-Type '" +
                               std::string(request.content_type) + "'");
    }
  }
  return std::nullopt;
}

}  // namespace guk::http
