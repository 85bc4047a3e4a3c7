#include "server/http/static_files.h"

#include <algorithm>
#include <array>

namespace guk::http {

namespace fs = std::filesystem;

std::string_view MimeType(std::string_view path) {
  const std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos || path.find('/', dot) != std::string_view::npos) {
    return "application/octet-stream";
  }
  std::string ext(path.substr(dot + 1));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "html" || ext == "htm") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "json" || ext == "map") return "application/json";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "png") return "image/png";
  if (ext == "jpg" || ext == "jpeg") return "image/jpeg";
  if (ext == "gif") return "image/gif";
  if (ext == "ico") return "image/x-icon";
  if (ext == "txt" || ext == "md") return "text/plain; charset=utf-8";
  if (ext == "csv") return "text/csv; charset=utf-8";
  if (ext == "wasm") return "application/wasm";
  if (ext == "woff2") return "font/woff2";
  if (ext == "woff") return "font/woff";
  return "application/octet-stream";
}

StaticFiles::StaticFiles(fs::path root) {
  std::error_code ec;
  fs::path canonical = fs::canonical(root, ec);
  if (!ec && fs::is_directory(canonical, ec)) root_ = std::move(canonical);
}

namespace {

bool Within(const fs::path& path, const fs::path& root) {
  const auto [r, p] = std::mismatch(root.begin(), root.end(), path.begin(), path.end());
  return r == root.end();
}

// The files of web/node_modules that the page loads (web/index.html: uPlot's style sheet and
// the import map's modules; web/js/plots.js and sweep-view.js: uPlot; web/js/figure.js:
// changedpi, which writes a PNG's DPI), relative to the root.
// Nothing else under node_modules is served.
constexpr std::array<std::string_view, 19> kServedModules = {
    "node_modules/uplot/dist/uPlot.min.css",
    "node_modules/uplot/dist/uPlot.esm.js",
    "node_modules/@codemirror/state/dist/index.js",
    "node_modules/@codemirror/view/dist/index.js",
    "node_modules/@codemirror/language/dist/index.js",
    "node_modules/@codemirror/commands/dist/index.js",
    "node_modules/@codemirror/lang-json/dist/index.js",
    "node_modules/@codemirror/lint/dist/index.js",
    "node_modules/@codemirror/autocomplete/dist/index.js",
    "node_modules/@codemirror/streamparser/dist/index.js",
    "node_modules/@lezer/common/dist/index.js",
    "node_modules/@lezer/highlight/dist/index.js",
    "node_modules/@lezer/lr/dist/index.js",
    "node_modules/@lezer/json/dist/index.js",
    "node_modules/@marijn/find-cluster-break/src/index.js",
    "node_modules/style-mod/src/style-mod.js",
    "node_modules/w3c-keyname/index.js",
    "node_modules/crelt/index.js",
    "node_modules/changedpi/src/index.js",
};

// A file the root may serve: any outside node_modules, and the page's modules inside it.
bool Served(const fs::path& relative) {
  if (relative.empty() || *relative.begin() != "node_modules") return true;
  return std::ranges::find(kServedModules, relative.generic_string()) != kServedModules.end();
}

}  // namespace

api::ApiResponse StaticFiles::Get(const std::string& target) const {
  const api::Target parsed = api::ParseTarget(target);
  if (!parsed.valid) {
    return api::Error(400, "bad_path", "malformed percent-encoding in the path", "");
  }
  const std::string& path = parsed.path;
  if (path.empty() || path.front() != '/' || path.find('\0') != std::string::npos ||
      path.find('\\') != std::string::npos) {
    return api::Error(400, "bad_path", "the path must start with / and hold no NUL or \\", "");
  }
  std::string_view rest(path);
  while (!rest.empty()) {
    rest.remove_prefix(1);
    const std::string_view segment = rest.substr(0, rest.find('/'));
    if (segment == "..") return api::Error(400, "bad_path", "'..' is not allowed in a path", "");
    rest.remove_prefix(segment.size());
  }
  if (!available()) {
    return api::Error(404, "not_found", "no web root is served (guk serve --web DIR)", "");
  }
  std::error_code ec;
  fs::path file = fs::canonical(root_ / fs::path(path).relative_path(), ec);
  if (!ec && fs::is_directory(file, ec)) file = fs::canonical(file / "index.html", ec);
  if (ec || !fs::is_regular_file(file, ec)) {
    return api::Error(404, "not_found", "no file " + path, "");
  }
  if (!Within(file, root_)) {
    return api::Error(403, "forbidden", "the path leads out of the web root", "");
  }
  if (!Served(file.lexically_relative(root_))) {
    return api::Error(404, "not_found",
                      "no file " + path + " (of node_modules, only the modules the page loads)",
                      "");
  }
  if (fs::file_size(file, ec) > kMaxFileBytes) {
    return api::Error(403, "forbidden", "the file is too large to serve", "");
  }
  api::Streamed out;
  out.content_type = std::string(MimeType(file.string()));
  out.body = api::FileBody{file.string()};
  return out;
}

}  // namespace guk::http
