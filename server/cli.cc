#include "server/cli.h"

#include <iostream>

namespace guk::cli {

namespace {

constexpr const char* kUsage =
    "usage: guk COMMAND ...\n"
    "  guk run SCENARIO.json|PRESET [--out DIR]   run to DIR/samples.csv and DIR/summary.json\n"
    "                                             (default DIR: ./out/NAME); a sweep writes one\n"
    "                                             folder per point\n"
    "  guk validate [--expanded] SCENARIO.json|PRESET\n"
    "                                             print the diagnostics JSON (--expanded: with\n"
    "                                             the explicit scenario, generators expanded)\n"
    "  guk serve [--host H] [--port P] [--db F] [--web DIR] [--workers N]   the server\n"
    "                                             (guk serve --help lists every option)\n"
    "exit status: 0 completed/valid, 1 run failed or breached, 2 bad input\n";

}  // namespace

int Main(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    (args.empty() ? std::cerr : std::cout) << kUsage;
    return args.empty() ? kExitBadInput : kExitOk;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "run") return RunCommand(rest);
  if (args[0] == "validate") return ValidateCommand(rest);
  if (args[0] == "serve") return ServeCommand(rest);
  if (args[0] == "--version") {
    std::cout << "guk " << GUK_VERSION << '\n';
    return kExitOk;
  }
  std::cerr << "error: unknown command '" << args[0] << "'\n" << kUsage;
  return kExitBadInput;
}

}  // namespace guk::cli
