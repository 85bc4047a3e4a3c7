#pragma once

// How the engine words values in its error messages, public so that the server's messages read
// the same: JSON pointers (RFC 6901), numbers and boxes. Every message of the form
// "PATH: MESSAGE" is built from these. Quoted strings and what a JSON value was instead are
// engine/scenario/error_format.h: they need the JSON library, which the core does not use.

#include <string>
#include <string_view>

#include "engine/scenario_config.h"

namespace guk {

// parent + "/" + key, with '~' and '/' in key escaped as ~0 and ~1.
std::string Pointer(std::string_view parent, std::string_view key);
std::string Pointer(std::string_view parent, std::size_t index);

// Integers as integers ("50", "-3"), everything else in shortest round-trip form ("0.1").
std::string FormatNumber(double value);
// A time in a message ("at t = 12.3456789"): nine significant digits, enough to find the step
// and short enough to read.
std::string FormatTime(double t);
// "x∈[-10,50], y∈[-15,15]".
std::string FormatBox(const Box& box);

}  // namespace guk
