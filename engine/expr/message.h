#pragma once

// Building the text of expression errors. Internal to the expr module.

#include <string>
#include <string_view>

namespace guk::expr {

// Concatenates strings, string_views and literals: Cat("unknown name '", name, "'"). Appending
// to one string also sidesteps GCC 12's false -Wrestrict on `"literal" + std::string(...)`.
template <typename... Parts>
std::string Cat(const Parts&... parts) {
  std::string text;
  (text += ... += parts);
  return text;
}

}  // namespace guk::expr
