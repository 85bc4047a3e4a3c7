#pragma once

// Who may do what, checked on a request's header before its body is read: the Host must be one
// of ours (DNS rebinding → 421); a browser's Origin on a change or a WebSocket upgrade must be
// the server's own origin (http:// and the Host the request names) or one of --allowed-origins
// (cross-site pages → 403); with a token every change and every WebSocket needs
// `Authorization: Bearer TOKEN`, which a GET (a WebSocket, a download link) may give as
// ?token=TOKEN instead (401); and a POST/PUT/PATCH body must be `application/json` (415: an HTML
// form cannot send that, so no form CSRF).

#include <optional>
#include <string>
#include <string_view>

#include "server/api/api_types.h"
#include "server/http/beast.h"
#include "server/serve_options.h"

namespace guk::http {

// The parts of a request header the checks read (Beast-free, so tests state them directly).
struct AccessRequest {
  std::string_view method;  // "GET", "POST", …
  std::string_view target;  // path and query as received
  std::string_view host;    // Host header ("" when absent)
  std::optional<std::string_view> origin;
  std::string_view authorization;
  std::string_view content_type;
  bool upgrade = false;   // a WebSocket upgrade
  bool has_body = false;  // a Content-Length above 0, or a Transfer-Encoding
};

// The fields of a Beast request header; the views point into it.
AccessRequest ReadAccess(const bhttp::request_header<>& header);

// nullopt when the request may go on; else the answer that refuses it.
std::optional<api::ApiResponse> CheckAccess(const ServeOptions& options,
                                            const AccessRequest& request);

// A Host header value (name or address, with or without a port) that names this server: an IP
// address (a rebinding attack needs a name), localhost or *.localhost, --host, the machine's own
// name, or one of --allowed-hosts ("*" any, ".example.org" the domain and its subdomains).
bool HostAllowed(const ServeOptions& options, std::string_view host);

// An origin `scheme://host[:port]` in the form a browser sends it: scheme and host in lower
// case, the scheme's default port (80 for http, 443 for https) left out. nullopt for anything
// else ("null", a path, user info, an empty host or a bad port).
std::optional<std::string> NormalOrigin(std::string_view origin);

// The Origin of a request is the server's own (http:// and the request's Host) or one of
// --allowed-origins.
bool OriginAllowed(const ServeOptions& options, std::string_view origin, std::string_view host);

// Compares a secret in time that depends only on the expected secret's length.
bool SameSecret(std::string_view given, std::string_view expected);

}  // namespace guk::http
