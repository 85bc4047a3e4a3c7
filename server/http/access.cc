#include "server/http/access.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>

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

// ?token=… of a URL (its key and value percent-decoded, as every query parameter is): a
// browser cannot set headers on a WebSocket or on a download link.
std::optional<std::string> QueryToken(std::string_view target) {
  const std::size_t question = target.find('?');
  if (question == std::string_view::npos) return std::nullopt;
  const api::Target parsed =
      api::ParseTarget(std::string(target.substr(question)).insert(0, 1, '/'));
  const auto it = parsed.query.find("token");
  if (!parsed.valid || it == parsed.query.end()) return std::nullopt;
  return it->second;
}

// The methods that may carry the token in the URL: a WebSocket upgrade is a GET, and so is
// every link a browser follows. A change sends it in the Authorization header, where it stays
// out of URLs that proxies, histories and logs keep.
bool QueryTokenMethod(std::string_view method) { return method == "GET" || method == "HEAD"; }

api::ApiResponse Refusal(int status, const std::string& code, const std::string& message) {
  return api::Error(status, code, message, "");
}

api::ApiResponse Unauthorized(const std::string& message) {
  api::ApiResponse out = Refusal(401, "unauthorized", message);
  api::HeadOf(out).headers.emplace_back("WWW-Authenticate", "Bearer realm=\"guk\"");
  return out;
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

std::optional<std::string> NormalOrigin(std::string_view origin) {
  origin = Trim(origin);
  const std::size_t separator = origin.find("://");
  if (separator == std::string_view::npos || separator == 0) return std::nullopt;
  const std::string scheme = Lower(origin.substr(0, separator));
  const bool scheme_ok = std::isalpha(static_cast<unsigned char>(scheme.front())) != 0 &&
                         std::all_of(scheme.begin(), scheme.end(), [](unsigned char c) {
                           return std::isalnum(c) != 0 || c == '+' || c == '-' || c == '.';
                         });
  const std::string_view authority = origin.substr(separator + 3);
  if (!scheme_ok || authority.empty() ||
      authority.find_first_of("/?#@\\ \t") != std::string_view::npos) {
    return std::nullopt;
  }
  // host, [v6 address] or either with :port
  std::string_view host = authority;
  std::optional<std::string_view> port;
  if (authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos || close == 1) return std::nullopt;
    host = authority.substr(0, close + 1);
    const std::string_view rest = authority.substr(close + 1);
    if (!rest.empty()) {
      if (rest.front() != ':') return std::nullopt;
      port = rest.substr(1);
    }
  } else {
    const std::size_t colon = authority.find(':');
    if (colon != std::string_view::npos) {
      if (authority.find(':', colon + 1) != std::string_view::npos) return std::nullopt;
      host = authority.substr(0, colon);
      port = authority.substr(colon + 1);
    }
  }
  if (host.empty()) return std::nullopt;
  std::string out = scheme + "://" + Lower(host);
  if (port) {
    unsigned number = 0;
    const auto [end, ec] = std::from_chars(port->data(), port->data() + port->size(), number);
    if (port->empty() || ec != std::errc() || end != port->data() + port->size() ||
        number > 65535) {
      return std::nullopt;
    }
    const bool default_port =
        (scheme == "http" && number == 80) || (scheme == "https" && number == 443);
    if (!default_port) out += ":" + std::to_string(number);
  }
  return out;
}

bool OriginAllowed(const ServeOptions& options, std::string_view origin, std::string_view host) {
  const std::optional<std::string> given = NormalOrigin(origin);
  if (!given) return false;
  // The page this server sent: the browser names it by the scheme, host and port it used,
  // and the request that page makes names the same host and port in Host.
  if (!Trim(host).empty() && given == NormalOrigin("http://" + std::string(Trim(host)))) {
    return true;
  }
  return std::any_of(
      options.allowed_origins.begin(), options.allowed_origins.end(),
      [&given](const std::string& allowed) { return NormalOrigin(allowed) == given; });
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
  // A browser names the page that sent a request; a change or a WebSocket from a page this
  // server did not send is refused (a script outside a browser sends no Origin).
  if (request.origin && (request.upgrade || Unsafe(request.method)) &&
      !OriginAllowed(options, *request.origin, request.host)) {
    const std::string origin(Trim(*request.origin));
    return Refusal(403, "origin_not_allowed",
                   "requests from pages of Origin '" + origin +
                       "' are refused: only this server's own origin (http://" +
                       std::string(Trim(request.host)) +
                       ") and those of --allowed-origins may change anything or open a stream" +
                       (NormalOrigin(origin) ? "; start guk serve with --allowed-origins " +
                                                   *NormalOrigin(origin) + " to accept it"
                                             : std::string()));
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
        if (given && !QueryTokenMethod(request.method)) {
          return Unauthorized("?token= is taken only on a GET (a WebSocket, a download link); a " +
                              std::string(request.method) +
                              " sends the token as Authorization: Bearer TOKEN");
        }
      }
      if (!given || !SameSecret(*given, options.token)) {
        return Unauthorized(
            std::string(given ? "the token is wrong" : "this needs the server's token") +
            ": send Authorization: Bearer TOKEN" +
            (QueryTokenMethod(request.method) ? " (or ?token=TOKEN in the URL of a GET)" : ""));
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
