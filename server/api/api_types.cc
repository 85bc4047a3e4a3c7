#include "server/api/api_types.h"

#include <optional>
#include <stdexcept>

namespace guk::api {

ApiResponse Json(int status, const nlohmann::json& body) {
  Ready out;
  out.status = status;
  out.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return out;
}

Head& HeadOf(ApiResponse& answer) {
  if (auto* ready = std::get_if<Ready>(&answer)) return *ready;
  if (auto* streamed = std::get_if<Streamed>(&answer)) return *streamed;
  throw std::logic_error("a deferred answer has no head yet");
}

const Head& HeadOf(const ApiResponse& answer) {
  if (const auto* ready = std::get_if<Ready>(&answer)) return *ready;
  if (const auto* streamed = std::get_if<Streamed>(&answer)) return *streamed;
  throw std::logic_error("a deferred answer has no head yet");
}

ApiResponse Error(int status, const std::string& code, const std::string& message,
                  const std::string& path, nlohmann::json extra) {
  nlohmann::json error = {{"code", code}, {"message", message}, {"path", path}};
  error.update(extra);
  return Json(status, {{"error", std::move(error)}});
}

namespace {

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::optional<std::string> PercentDecode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text[k] != '%') {
      out += text[k];
      continue;
    }
    if (k + 2 >= text.size()) return std::nullopt;
    const int hi = HexValue(text[k + 1]);
    const int lo = HexValue(text[k + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out += static_cast<char>(hi * 16 + lo);
    k += 2;
  }
  return out;
}

Target ParseTarget(const std::string& target) {
  Target out;
  const std::size_t question = target.find('?');
  const std::string_view raw_path = std::string_view(target).substr(0, question);
  auto path = PercentDecode(raw_path);
  if (!path) {
    out.valid = false;
    return out;
  }
  out.path = std::move(*path);
  if (question == std::string::npos) return out;
  std::string_view query = std::string_view(target).substr(question + 1);
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    if (pair.empty()) continue;
    const std::size_t eq = pair.find('=');
    auto key = PercentDecode(pair.substr(0, eq));
    auto value =
        PercentDecode(eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1));
    if (!key || !value) {
      out.valid = false;
      return out;
    }
    out.query[*key] = *value;
  }
  return out;
}

}  // namespace guk::api
