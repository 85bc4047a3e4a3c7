#pragma once

// The table of `guk serve` options (Drake's simulator_config: a plain struct, options picked by
// name). Each row gives the flag, its value's placeholder, its help, how to set it from text and
// how to show it; the environment variable, --help and --check-config are all made from the table,
// so an option added here has its GUK_* variable and its help line without more code.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "server/serve_options.h"

namespace guk::detail {

struct ServeFlag {
  std::string name;   // "max-body": --max-body and GUK_MAX_BODY
  std::string value;  // "BYTES"; empty for a switch such as --token-reads
  std::string help;
  // Sets the option from text: "" when it did, else what the value must be ("a positive integer").
  std::function<std::string(ServeOptions&, const std::string&)> apply;
  std::function<std::string(const ServeOptions&)> show;  // the value as text
  bool secret = false;                                   // shown masked by --check-config
};

const std::vector<ServeFlag>& ServeFlags();

// GUK_ and the name in upper case with '-' → '_'.
std::string EnvironmentName(std::string_view flag_name);

}  // namespace guk::detail
