#pragma once

// Runs a program (sbatch, squeue, scancel) without a shell, so no argument is ever re-parsed,
// and collects what it printed.

#include <string>
#include <vector>

namespace guk::sweeps {

struct ProcessResult {
  int exit_code = -1;  // -1: it could not be started or was killed by a signal
  std::string out;
  std::string err;
};

// argv[0] is looked up on the PATH.
ProcessResult RunProcess(const std::vector<std::string>& argv);

}  // namespace guk::sweeps
