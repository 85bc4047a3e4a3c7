#include "engine/error_format.h"

#include <charconv>
#include <cmath>

namespace guk {

using nlohmann::json;

std::string Pointer(std::string_view parent, std::string_view key) {
  std::string out(parent);
  out += '/';
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Pointer(std::string_view parent, std::size_t index) {
  return std::string(parent) + "/" + std::to_string(index);
}

std::string FormatNumber(double value) {
  if (std::isfinite(value) && value == std::trunc(value) && std::abs(value) < 1e15) {
    return std::to_string(static_cast<long long>(value));
  }
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, end);
}

std::string Quote(std::string_view text) {
  constexpr std::size_t kMax = 40;
  std::string shown(text);
  if (shown.size() > kMax) {
    std::size_t cut = kMax - 3;
    while (cut > 0 && (static_cast<unsigned char>(shown[cut]) & 0xC0) == 0x80) --cut;
    shown = shown.substr(0, cut) + "...";
  }
  return json(shown).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string Describe(const json& value) {
  switch (value.type()) {
    case json::value_t::string:
      return "string " + Quote(value.get_ref<const std::string&>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "number " + value.dump();
    case json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case json::value_t::null:
      return "null";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "binary data";
  }
}

std::string FormatBox(const Box& box) {
  return "x∈[" + FormatNumber(box.x_lo) + "," + FormatNumber(box.x_hi) + "], y∈[" +
         FormatNumber(box.y_lo) + "," + FormatNumber(box.y_hi) + "]";
}

}  // namespace guk
