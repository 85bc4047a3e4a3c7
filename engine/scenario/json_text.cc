#include "engine/scenario/json_text.h"

#include <algorithm>
#include <optional>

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

// nlohmann's texts: "[json.exception.parse_error.101] parse error at line 1, column 2: detail"
// and "[json.exception.out_of_range.406] number overflow parsing '1e400'": the detail alone.
std::string Detail(const std::string& what) {
  const std::size_t tag = what.find("] ");
  std::string detail = tag == std::string::npos ? what : what.substr(tag + 2);
  if (detail.rfind("parse error", 0) == 0) {
    const std::size_t colon = detail.find(": ");
    if (colon != std::string::npos) detail = detail.substr(colon + 2);
  }
  return detail;
}

// nlohmann's DOM builder, with every error (a syntax error, a number too large for a double)
// kept with the byte where it happened instead of thrown without one.
class PositionedDomParser : public nlohmann::json_sax<nlohmann::json> {
 public:
  using json = nlohmann::json;
  explicit PositionedDomParser(json& result) : dom_(result, false) {}

  bool null() override { return dom_.null(); }
  bool boolean(bool value) override { return dom_.boolean(value); }
  bool number_integer(number_integer_t value) override { return dom_.number_integer(value); }
  bool number_unsigned(number_unsigned_t value) override { return dom_.number_unsigned(value); }
  bool number_float(number_float_t value, const string_t& text) override {
    return dom_.number_float(value, text);
  }
  bool string(string_t& value) override { return dom_.string(value); }
  bool binary(binary_t& value) override { return dom_.binary(value); }
  bool start_object(std::size_t size) override { return dom_.start_object(size); }
  bool key(string_t& value) override { return dom_.key(value); }
  bool end_object() override { return dom_.end_object(); }
  bool start_array(std::size_t size) override { return dom_.start_array(size); }
  bool end_array() override { return dom_.end_array(); }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& error) override {
    error_byte_ = position == 0 ? 0 : position - 1;
    error_ = Detail(error.what());
    return false;
  }

  const std::optional<std::string>& error() const { return error_; }
  std::size_t error_byte() const { return error_byte_; }

 private:
  nlohmann::detail::json_sax_dom_parser<json> dom_;
  std::optional<std::string> error_;
  std::size_t error_byte_ = 0;
};

}  // namespace

std::variant<nlohmann::json, JsonTextError> ParseJsonText(std::string_view text, int max_depth) {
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
        return JsonTextError{{"", "JSON nesting deeper than " + std::to_string(max_depth) +
                                      " levels at " + Where(text, k)},
                             JsonTextErrorCode::kTooDeep};
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  nlohmann::json document;
  PositionedDomParser parser(document);
  const bool ok = nlohmann::json::sax_parse(text, &parser);
  if (!ok || parser.error()) {
    const std::string detail = parser.error().value_or("not a JSON document");
    return JsonTextError{
        {"", "invalid JSON at " + Where(text, parser.error_byte()) + ": " + detail},
        JsonTextErrorCode::kInvalid};
  }
  return document;
}

}  // namespace guk
