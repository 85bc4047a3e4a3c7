#include "server/serve_options.h"

#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "server/cli.h"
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

// `guk serve --help` is ServeUsage(), made from the table like the options.
class ServeHelp : public CLI::FormatterBase {
 public:
  std::string make_help(const CLI::App*, std::string, CLI::AppFormatMode) const override {
    return ServeUsage();
  }
};

}  // namespace

void AddServeOptions(CLI::App& serve) {
  serve.formatter(std::make_shared<ServeHelp>());
  serve.allow_extras();  // named by ServeOptionsOf
  for (const ServeFlag& flag : ServeFlags()) {
    // Every value is kept as given, in order (take_all); the table's apply reads it.
    if (flag.value.empty()) {
      serve.add_flag("--" + flag.name, flag.help)->take_all();
    } else {
      serve.add_option("--" + flag.name, flag.help)->type_name(flag.value)->take_all();
    }
  }
}

std::optional<ServeOptions> ServeOptionsOf(const CLI::App& serve, const Environment& environment) {
  ServeOptions o;
  // Every variable that is set must be right, also when a flag overrides it.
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
  if (const std::vector<std::string> extras = serve.remaining(); !extras.empty()) {
    const std::string& key = extras.front();
    std::cerr << "error: "
              << (key.starts_with("--") ? "unknown option '" + key.substr(0, key.find('='))
                                        : "unexpected argument '" + key)
              << "'; see guk serve --help\n";
    return std::nullopt;
  }
  // The flags in the order given: a flag given twice keeps its last value.
  std::map<const CLI::Option*, std::pair<const ServeFlag*, std::size_t>> seen;
  for (const ServeFlag& flag : ServeFlags()) {
    seen[serve.get_option_no_throw("--" + flag.name)] = {&flag, 0};
  }
  for (const CLI::Option* option : serve.parse_order()) {
    auto& [flag, taken] = seen.at(option);
    const std::string& value = option->results().at(taken++);
    if (const std::string must = flag->apply(o, value); !must.empty()) {
      std::cerr << "error: --" << flag->name << " must be " << must << ", got '" << value << "'\n";
      return std::nullopt;
    }
  }
  if (o.workers == 0) o.workers = std::max(1u, std::thread::hardware_concurrency());
  return o;
}

std::optional<ServeOptions> ParseServeArgs(const std::vector<std::string>& args,
                                           const Environment& environment) {
  CLI::App serve("", "guk serve");
  AddServeOptions(serve);
  const cli::Parsed parsed = cli::ParseArguments(serve, args);
  if (parsed != cli::Parsed::kArguments) return std::nullopt;
  return ServeOptionsOf(serve, environment);
}

}  // namespace guk
