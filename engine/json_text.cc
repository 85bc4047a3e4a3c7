#include "engine/json_text.h"

#include <algorithm>

namespace guk {

namespace {

std::string Where(std::string_view text, std::size_t byte) {
  byte = std::min(byte, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t k = 0; k < byte; ++k) {
    if (text[k] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace

std::variant<nlohmann::json, ValidationError> ParseJsonText(std::string_view text, int max_depth) {
  // Depth first, without recursion, so a hostile document cannot exhaust the stack.
  int depth = 0;
  bool in_string = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (in_string) {
      if (c == '\\') {
        ++k;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        return ValidationError{"", "JSON nesting deeper than " + std::to_string(max_depth) +
                                       " levels at " + Where(text, k)};
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    // nlohmann's text: "[json.exception.parse_error.101] parse error at line 1, column 2: …".
    const std::size_t colon = what.find(": ");
    const std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    const std::size_t byte = e.byte == 0 ? 0 : e.byte - 1;
    return ValidationError{"", "invalid JSON at " + Where(text, byte) + ": " + detail};
  }
}

}  // namespace guk
