#include "server/serve_options.h"

#include <cstdlib>
#include <iostream>
#include <sstream>
#include <thread>

#include "server/serve_flags.h"

namespace guk {

using detail::ServeFlag;
using detail::ServeFlags;

std::optional<std::string> ProcessEnvironment(const std::string& name) {
  const char* value = std::getenv(name.c_str());
  if (value == nullptr) return std::nullopt;
  return std::string(value);
}

std::string ServeUsage() {
  const ServeOptions defaults;
  std::ostringstream out;
  out << "usage: guk serve [--OPTION VALUE | --OPTION=VALUE]…\n"
         "Each option may also come from its environment variable; a flag wins over it.\n\n";
  for (const ServeFlag& flag : ServeFlags()) {
    std::string left = "  --" + flag.name + (flag.value.empty() ? "" : " " + flag.value);
    if (left.size() < 32) left.resize(32, ' ');
    std::string shown = flag.show(defaults);
    if (flag.name == "workers") shown = "one per core";
    if (flag.secret || shown.empty()) shown = "none";
    out << left << flag.help << "\n"
        << std::string(32, ' ') << detail::EnvironmentName(flag.name) << ", default " << shown
        << "\n";
  }
  out << "\nSwitches (--token-reads, --check-config) take no value on the command line; their\n"
         "variables take true/false. --help prints this.\n";
  return out.str();
}

std::string DescribeServeOptions(const ServeOptions& options) {
  std::ostringstream out;
  for (const ServeFlag& flag : ServeFlags()) {
    if (flag.name == "check-config") continue;
    std::string shown = flag.show(options);
    if (flag.secret && !shown.empty()) shown = "(set)";
    out << detail::EnvironmentName(flag.name) << '=' << shown << '\n';
  }
  return out.str();
}

namespace {

const ServeFlag* FindFlag(const std::string& name) {
  for (const ServeFlag& flag : ServeFlags()) {
    if (flag.name == name) return &flag;
  }
  return nullptr;
}

}  // namespace

std::optional<ServeOptions> ParseServeArgs(const std::vector<std::string>& args,
                                           const Environment& environment) {
  ServeOptions o;
  // The environment first, so that a flag given as well overrides its variable.
  for (const ServeFlag& flag : ServeFlags()) {
    const std::string variable = detail::EnvironmentName(flag.name);
    const std::optional<std::string> value = environment(variable);
    if (!value) continue;
    if (const std::string must = flag.apply(o, *value); !must.empty()) {
      std::cerr << "error: environment variable " << variable << " must be " << must << ", got '"
                << *value << "'\n";
      return std::nullopt;
    }
  }
  for (std::size_t k = 0; k < args.size(); ++k) {
    std::string key = args[k];
    std::optional<std::string> value;
    if (const std::size_t eq = key.find('='); key.starts_with("--") && eq != std::string::npos) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
    }
    const ServeFlag* flag = key.starts_with("--") ? FindFlag(key.substr(2)) : nullptr;
    if (flag == nullptr) {
      std::cerr << "error: " << (key.starts_with("--") ? "unknown option" : "unexpected argument")
                << " '" << key << "'; see guk serve --help\n";
      return std::nullopt;
    }
    if (!value && flag->value.empty()) value = "true";  // a switch
    if (!value) {
      if (k + 1 >= args.size()) {
        std::cerr << "error: " << key << " needs a value (" << flag->value << ")\n";
        return std::nullopt;
      }
      value = args[++k];
    }
    if (const std::string must = flag->apply(o, *value); !must.empty()) {
      std::cerr << "error: " << key << " must be " << must << ", got '" << *value << "'\n";
      return std::nullopt;
    }
  }
  if (o.workers == 0) o.workers = std::max(1u, std::thread::hardware_concurrency());
  return o;
}

}  // namespace guk
