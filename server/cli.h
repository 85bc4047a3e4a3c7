#pragma once

// The `guk` command line: `guk run`, `guk validate` (DESIGN §5 contracts), `guk serve` (§4),
// `guk sweep submit` and `guk import`. server/cli.cc declares every command and its options
// with CLI11 and hands each command its arguments as the struct below.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace guk {
struct ServeOptions;
}  // namespace guk

namespace guk::cli {

// Exit codes of DESIGN §5.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // failed or breached
inline constexpr int kExitBadInput = 2;

int Main(const std::vector<std::string>& args);

// `guk run SCENARIO.json|PRESET [--out DIR] [--mcap FILE] [--point K | --list]`.
struct RunArgs {
  std::string input;
  std::optional<std::string> out;
  std::optional<std::string> mcap;   // --mcap FILE: the run as an MCAP file too (a scenario's)
  std::optional<std::size_t> point;  // --point K: point K of a sweep alone
  bool list = false;                 // --list: the expanded points as JSON lines
};

// `guk validate [--expanded] SCENARIO.json|PRESET`.
struct ValidateArgs {
  std::string input;
  bool expanded = false;
};

// `guk sweep submit SWEEP --slurm --spool DIR [--max-parallel P] [--slurm-options "…"]`.
struct SweepSubmitArgs {
  std::string input;
  std::string spool;
  int max_parallel = 0;
  std::string slurm_options;
};

// `guk import SPOOL/SWEEP [--db DB]`.
struct ImportArgs {
  std::string folder;
  std::string db = "./data/guk.db";
};

int RunCommand(const RunArgs& args);
int ValidateCommand(const ValidateArgs& args);
int ServeCommand(const ServeOptions& options);
int SweepSubmitCommand(const SweepSubmitArgs& args);
int ImportCommand(const ImportArgs& args);

enum class Parsed { kArguments, kHelp, kBadInput };

// Parses args into app (CLI11, extras allowed: the caller names them). --help prints the help
// of the command it follows; an option missing its value prints "error: --NAME needs a value".
Parsed ParseArguments(CLI::App& app, const std::vector<std::string>& args);

}  // namespace guk::cli
