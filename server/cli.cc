#include "server/cli.h"

#include <charconv>
#include <iostream>
#include <limits>
#include <memory>

#include <CLI/CLI.hpp>

#include "server/serve_options.h"

namespace guk::cli {

namespace {

constexpr const char* kUsage =
    "usage: guk COMMAND ...\n"
    "  guk run SCENARIO.json|PRESET [--out DIR]   run to DIR/samples.csv and DIR/summary.json\n"
    "                                             (default DIR: ./out/NAME); a sweep writes one\n"
    "                                             folder per point and DIR/summary.csv\n"
    "  guk run SCENARIO --mcap FILE               the run as an MCAP file too (Foxglove)\n"
    "  guk run SWEEP --point K [--out DIR]        point K of a sweep alone (K from 0)\n"
    "  guk run SWEEP --list                       the expanded points as JSON lines\n"
    "  guk sweep submit SWEEP --slurm --spool DIR one Slurm job array for the sweep\n"
    "  guk import SPOOL/SWEEP --db DB             store a spooled sweep's finished points\n"
    "  guk validate [--expanded] SCENARIO.json|PRESET\n"
    "                                             print the diagnostics JSON (--expanded: with\n"
    "                                             the explicit scenario, generators expanded)\n"
    "  guk serve [--host H] [--port P] [--db F] [--web DIR] [--workers N]   the server\n"
    "                                             (guk serve --help lists every option)\n"
    "  guk COMMAND --help                         the options of one command\n"
    "exit status: 0 completed/valid, 1 run failed or breached, 2 bad input\n";

constexpr const char* kSweepUsage =
    "usage: guk sweep submit SWEEP.json|PRESET --slurm --spool DIR [--max-parallel P]\n"
    "                        [--slurm-options \"--partition=x ...\"]\n"
    "  writes DIR/cli-N/ (sweep.json with every point, job.sh) and submits one job array;\n"
    "  then guk import DIR/cli-N --db DB\n";

// A help text of our own in place of CLI11's (`guk --help`, `guk sweep --help`).
class FixedHelp : public CLI::FormatterBase {
 public:
  explicit FixedHelp(std::string text) : text_(std::move(text)) {}
  std::string make_help(const CLI::App*, std::string, CLI::AppFormatMode) const override {
    return text_;
  }

 private:
  std::string text_;
};

// The first argument the command did not take, as "error: unexpected argument 'X'".
bool NoExtras(const CLI::App& command, const std::string& usage = "") {
  const std::vector<std::string> extras = command.remaining();
  if (extras.empty()) return true;
  std::cerr << "error: unexpected argument '" << extras.front() << "'\n" << usage;
  return false;
}

// K of --point K: a whole number from 0.
std::optional<std::size_t> PointNumber(const std::string& text) {
  std::size_t point = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), point);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return point;
}

}  // namespace

Parsed ParseArguments(CLI::App& app, const std::vector<std::string>& args) {
  // CLI11 takes the arguments from the back. "--NAME=" gives NAME the empty value (CLI11 alone
  // would take the next argument as its value).
  std::vector<std::string> reversed;
  for (auto it = args.rbegin(); it != args.rend(); ++it) {
    if (it->starts_with("--") && it->size() > 3 && it->back() == '=' &&
        it->find('=') == it->size() - 1) {
      reversed.emplace_back();
      reversed.push_back(it->substr(0, it->size() - 1));
    } else {
      reversed.push_back(*it);
    }
  }
  try {
    app.parse(reversed);
    return Parsed::kArguments;
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return Parsed::kHelp;
  } catch (const CLI::ArgumentMismatch& e) {
    // Every option takes the argument after it, whatever it is: only the last one can lack it.
    const CLI::App* command = &app;
    while (!command->get_subcommands().empty()) command = command->get_subcommands().front();
    const std::string last = args.empty() ? "" : args.back();
    if (const CLI::Option* option = command->get_option_no_throw(last)) {
      std::cerr << "error: " << last << " needs a value (" << option->get_type_name() << ")\n";
    } else {
      std::cerr << "error: " << e.what() << '\n';
    }
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << '\n';
  }
  return Parsed::kBadInput;
}

int Main(const std::vector<std::string>& args) {
  if (args.empty()) {
    std::cerr << kUsage;
    return kExitBadInput;
  }
  CLI::App app("", "guk");
  app.allow_extras();            // every command names what it did not take
  app.require_subcommand(0, 1);  // after the command, its arguments only
  app.option_defaults()->take_last();
  bool version = false;
  app.add_flag("--version", version, "the version of guk");

  RunArgs run_args;
  std::optional<std::string> point;
  CLI::App* run = app.add_subcommand(
      "run",
      "Runs a scenario to DIR/samples.csv and DIR/summary.json, or a sweep to one folder "
      "per point and DIR/summary.csv.");
  run->add_option("SCENARIO", run_args.input, "a scenario or sweep file (.json) or a preset's name")
      ->type_name("");
  run->add_option("--out", run_args.out, "the folder (default: ./out/NAME)")->type_name("DIR");
  run->add_option("--mcap", run_args.mcap,
                  "also write the run as an MCAP file (Foxglove topics, log time = simulated time)")
      ->type_name("FILE");
  run->add_option("--point", point, "point K of a sweep alone (K from 0)")->type_name("K");
  run->add_flag("--list", run_args.list, "a sweep's expanded points as JSON lines");

  ValidateArgs validate_args;
  CLI::App* validate = app.add_subcommand(
      "validate", "Prints the diagnostics JSON of a scenario; exit 2 when it is invalid.");
  validate
      ->add_option("SCENARIO", validate_args.input, "a scenario file (.json) or a preset's name")
      ->type_name("");
  validate->add_flag("--expanded", validate_args.expanded,
                     "with the explicit scenario, generators expanded");

  CLI::App* serve = app.add_subcommand("serve", "The server: API, WebSocket and dashboard.");
  AddServeOptions(*serve);

  SweepSubmitArgs sweep_args;
  bool slurm = false;
  std::string max_parallel = "0";
  CLI::App* sweep = app.add_subcommand("sweep", "Submits a sweep to a batch scheduler.");
  sweep->formatter(std::make_shared<FixedHelp>(kSweepUsage));
  sweep->require_subcommand(0, 1);
  CLI::App* submit = sweep->add_subcommand("submit", "One Slurm job array for the sweep.");
  submit->add_option("SWEEP", sweep_args.input, "a sweep file (.json) or a preset's name")
      ->type_name("");
  submit->add_flag("--slurm", slurm, "submit to Slurm (sbatch)");
  submit->add_option("--spool", sweep_args.spool, "a folder the compute nodes share")
      ->type_name("DIR");
  submit->add_option("--max-parallel", max_parallel, "array tasks at once (0: Slurm decides)")
      ->type_name("P");
  submit
      ->add_option("--slurm-options", sweep_args.slurm_options,
                   "extra sbatch options, split at spaces")
      ->type_name("\"OPTIONS\"");

  ImportArgs import_args;
  CLI::App* import = app.add_subcommand(
      "import", "Stores a spooled sweep's finished points as runs of one sweep.");
  import->add_option("SPOOL/SWEEP", import_args.folder, "the sweep's spool folder")->type_name("");
  import->add_option("--db", import_args.db, "SQLite database")
      ->type_name("DB")
      ->capture_default_str();

  // After the commands, which would otherwise inherit it.
  app.formatter(std::make_shared<FixedHelp>(kUsage));

  switch (ParseArguments(app, args)) {
    case Parsed::kArguments:
      break;
    case Parsed::kHelp:
      return kExitOk;
    case Parsed::kBadInput:
      return kExitBadInput;
  }

  if (run->parsed()) {
    if (!NoExtras(*run)) return kExitBadInput;
    if (point) {
      run_args.point = PointNumber(*point);
      if (!run_args.point) {
        std::cerr << "error: --point must be a point number K >= 0, got '" << *point << "'\n";
        return kExitBadInput;
      }
    }
    if (run_args.input.empty()) {
      std::cerr << "error: missing scenario: guk run SCENARIO.json|PRESET [--out DIR] "
                   "[--point K | --list]\n";
      return kExitBadInput;
    }
    return RunCommand(run_args);
  }
  if (validate->parsed()) {
    if (validate_args.input.empty() || !validate->remaining().empty()) {
      std::cerr << "error: usage: guk validate [--expanded] SCENARIO.json|PRESET\n";
      return kExitBadInput;
    }
    return ValidateCommand(validate_args);
  }
  if (serve->parsed()) {
    const std::optional<ServeOptions> options = ServeOptionsOf(*serve);
    return options ? ServeCommand(*options) : kExitBadInput;
  }
  if (sweep->parsed()) {
    if (!submit->parsed()) {
      const std::vector<std::string> extras = sweep->remaining();
      std::cerr << (extras.empty() ? "error: missing subcommand\n"
                                   : "error: unknown subcommand '" + extras.front() + "'\n")
                << kSweepUsage;
      return kExitBadInput;
    }
    if (!NoExtras(*submit, kSweepUsage)) return kExitBadInput;
    const std::optional<std::size_t> parallel = PointNumber(max_parallel);
    if (!parallel || *parallel > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
      std::cerr << "error: --max-parallel must be an integer >= 0\n";
      return kExitBadInput;
    }
    sweep_args.max_parallel = static_cast<int>(*parallel);
    if (sweep_args.input.empty() || sweep_args.spool.empty() || !slurm) {
      std::cerr << "error: guk sweep submit needs a sweep, --slurm and --spool DIR\n"
                << kSweepUsage;
      return kExitBadInput;
    }
    return SweepSubmitCommand(sweep_args);
  }
  if (import->parsed()) {
    if (!NoExtras(*import, "usage: guk import SPOOL/SWEEP --db DB\n")) return kExitBadInput;
    if (import_args.folder.empty()) {
      std::cerr << "error: missing folder: guk import SPOOL/SWEEP --db DB\n";
      return kExitBadInput;
    }
    return ImportCommand(import_args);
  }
  if (version) {
    std::cout << "guk " << GUK_VERSION << '\n';
    return kExitOk;
  }
  const std::vector<std::string> extras = app.remaining();
  if (!extras.empty() && extras.front() == "help") {
    std::cout << kUsage;
    return kExitOk;
  }
  std::cerr << "error: unknown command '" << (extras.empty() ? args.front() : extras.front())
            << "'\n"
            << kUsage;
  return kExitBadInput;
}

}  // namespace guk::cli
