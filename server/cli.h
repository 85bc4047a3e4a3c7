#pragma once

// The `guk` command line: `guk run`, `guk validate` (DESIGN §5 contracts), `guk serve` (§4).

#include <string>
#include <vector>

namespace guk::cli {

// Exit codes of DESIGN §5.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // failed or breached
inline constexpr int kExitBadInput = 2;

int Main(const std::vector<std::string>& args);

int RunCommand(const std::vector<std::string>& args);
int ValidateCommand(const std::vector<std::string>& args);
int ServeCommand(const std::vector<std::string>& args);
int SweepCommand(const std::vector<std::string>& args);   // guk sweep submit
int ImportCommand(const std::vector<std::string>& args);  // guk import

}  // namespace guk::cli
