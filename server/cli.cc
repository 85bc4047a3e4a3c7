#include "server/cli.h"

#include <iostream>

namespace guk::cli {

namespace {

constexpr const char* kUsage =
    "usage: guk COMMAND ...\n"
    "  guk run SCENARIO.json|PRESET [--out DIR]   run to DIR/samples.csv and DIR/summary.json\n"
    "                                             (default DIR: ./out/NAME); a sweep writes one\n"
    "                                             folder per point and DIR/summary.csv\n"
    "  guk run SWEEP --point K [--out DIR]        point K of a sweep alone (K from 0)\n"
    "  guk run SWEEP --list                       the expanded points as JSON lines\n"
    "  guk sweep submit SWEEP --slurm --spool DIR one Slurm job array for the sweep\n"
    "  guk import SPOOL/SWEEP --db DB             store a spooled sweep's finished points\n"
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
  if (args[0] == "sweep") return SweepCommand(rest);
  if (args[0] == "import") return ImportCommand(rest);
  if (args[0] == "--version") {
    std::cout << "guk " << GUK_VERSION << '\n';
    return kExitOk;
  }
  std::cerr << "error: unknown command '" << args[0] << "'\n" << kUsage;
  return kExitBadInput;
}

}  // namespace guk::cli
