#include "server/api/query.h"

#include <charconv>
#include <cmath>

namespace guk::api {

namespace {

ApiResponse Bad(const std::string& name, const std::string& what, const std::string& got) {
  return Error(400, "invalid_parameter", name + " must be " + what + ", got '" + got + "'",
               "?" + name);
}

}  // namespace

std::variant<double, ApiResponse> QueryNumber(const Target& target, const std::string& name,
                                              double fallback) {
  const auto it = target.query.find(name);
  if (it == target.query.end()) return fallback;
  const std::string& text = it->second;
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() ||
      !std::isfinite(value)) {
    return Bad(name, "a number (simulated seconds)", text);
  }
  return value;
}

std::variant<std::int64_t, ApiResponse> QueryInteger(const Target& target, const std::string& name,
                                                     std::int64_t fallback, std::int64_t lo,
                                                     std::int64_t hi) {
  const auto it = target.query.find(name);
  if (it == target.query.end()) return fallback;
  const std::string& text = it->second;
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || value < lo ||
      value > hi) {
    return Bad(name, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
               text);
  }
  return value;
}

std::variant<TableFormat, ApiResponse> QueryFormat(const Target& target) {
  const auto it = target.query.find("format");
  if (it == target.query.end() || it->second == "json") return TableFormat::kJson;
  if (it->second == "csv") return TableFormat::kCsv;
  return Bad("format", "json or csv", it->second);
}

std::variant<Paging, ApiResponse> ReadPaging(const Target& target) {
  Paging out;
  auto limit = QueryInteger(target, "limit", out.limit, 1, kMaxPageLimit);
  if (auto* error = std::get_if<ApiResponse>(&limit)) return std::move(*error);
  auto offset = QueryInteger(target, "offset", 0, 0, std::int64_t{1} << 53);
  if (auto* error = std::get_if<ApiResponse>(&offset)) return std::move(*error);
  out.limit = std::get<std::int64_t>(limit);
  out.offset = std::get<std::int64_t>(offset);
  return out;
}

}  // namespace guk::api
