#include "engine/value_format.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace guk {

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

std::string FormatTime(double t) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", t);
  return buffer;
}

std::string FormatBox(const Box& box) {
  return "x∈[" + FormatNumber(box.x_lo) + "," + FormatNumber(box.x_hi) + "], y∈[" +
         FormatNumber(box.y_lo) + "," + FormatNumber(box.y_hi) + "]";
}

}  // namespace guk
