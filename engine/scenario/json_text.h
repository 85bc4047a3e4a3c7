#pragma once

// Reading JSON text with errors a user can act on: line and column, and a depth limit.

#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "engine/scenario_config.h"

namespace guk {

// The document, or an error with path "" and a message "invalid JSON at line L, column C: …"
// or "JSON nesting deeper than 64 levels at line L, column C".
std::variant<nlohmann::json, ValidationError> ParseJsonText(std::string_view text,
                                                            int max_depth = 64);

}  // namespace guk
