#pragma once

// The public error-format API of the scenario format: the core's wording (engine/value_format.h:
// pointers, numbers, boxes) and the two helpers that need the JSON library, a quoted string and
// what a JSON value was instead. The server words its own messages with these, so that an
// error reads the same whether the engine or the server found it.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "engine/value_format.h"

namespace guk {

// A string as a JSON literal for messages: quoted, escaped, invalid UTF-8 replaced, and cut
// after about 40 characters.
std::string Quote(std::string_view text);
// "string \"abc\"", "number 3", "an array", "an object", "null", "true" — what was found
// instead.
std::string Describe(const nlohmann::json& value);

}  // namespace guk
