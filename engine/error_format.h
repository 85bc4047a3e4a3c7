#pragma once

// How the engine words values in its error messages, public so that the server's messages read
// the same: JSON pointers (RFC 6901), numbers, quoted strings, what was found instead, boxes.
// Every message of the form "PATH: MESSAGE" is built from these.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "engine/scenario.h"

namespace guk {

// parent + "/" + key, with '~' and '/' in key escaped as ~0 and ~1.
std::string Pointer(std::string_view parent, std::string_view key);
std::string Pointer(std::string_view parent, std::size_t index);

// Integers as integers ("50", "-3"), everything else in shortest round-trip form ("0.1").
std::string FormatNumber(double value);
// A string as a JSON literal for messages: quoted, escaped, invalid UTF-8 replaced, and cut
// after about 40 characters.
std::string Quote(std::string_view text);
// "string \"abc\"", "number 3", "array", "object", "null", "true" — what was found instead.
std::string Describe(const nlohmann::json& value);
// "x∈[-10,50], y∈[-15,15]".
std::string FormatBox(const Box& box);

}  // namespace guk
