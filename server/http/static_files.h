#pragma once

// The web root served on `/` (DESIGN §4): only files under the root, after decoding the URL;
// `..` segments, NUL, backslashes and symlinks that lead out of the root are refused. Of
// node_modules, only the files the page loads are served (404 for the rest).

#include <filesystem>
#include <string>
#include <string_view>

#include "server/api/api_types.h"

namespace guk::http {

// "text/javascript; charset=utf-8" for .js and .mjs, and so on; application/octet-stream
// for what is not known.
std::string_view MimeType(std::string_view path);

class StaticFiles {
 public:
  explicit StaticFiles(std::filesystem::path root);

  bool available() const { return !root_.empty(); }
  const std::filesystem::path& root() const { return root_; }

  // The file for a GET target ("/" and folders give their index.html) as an answer whose
  // `file` names it (the connection streams it from disk); errors as JSON.
  api::ApiResponse Get(const std::string& target) const;

  static constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{256} << 20;

 private:
  std::filesystem::path root_;  // canonical, or empty when the folder does not exist
};

}  // namespace guk::http
