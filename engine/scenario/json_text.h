#pragma once

// Reading JSON text with errors a user can act on: line and column, and a depth limit.

#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "engine/scenario_config.h"

namespace guk {

// Why a text is not a document: not JSON at all, or JSON nested deeper than the limit.
enum class JsonTextErrorCode { kInvalid, kTooDeep };

// path "" (the whole text) and a message "invalid JSON at line L, column C: …" (kInvalid) or
// "JSON nesting deeper than 64 levels at line L, column C" (kTooDeep).
struct JsonTextError : ValidationError {
  JsonTextErrorCode code = JsonTextErrorCode::kInvalid;
};

// The document, or what is wrong with the text and where.
std::variant<nlohmann::json, JsonTextError> ParseJsonText(std::string_view text,
                                                          int max_depth = 64);

}  // namespace guk
