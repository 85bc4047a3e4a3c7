#pragma once

// A sweep on Slurm: its spool folder (shared by the login node and the compute nodes) and the
// Slurm commands that run it as one job array.
//   DIR/sweep.json         the sweep with every point written out (what the tasks expand)
//   DIR/job.sh             one array task: guk run DIR/sweep.json --point K --out DIR/points/K
//   DIR/points/K/          samples.csv and summary.json of point K
//   DIR/logs/K.out         the task's stdout and stderr
//   DIR/job_id             the Slurm job id

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace guk::sweeps {

struct SlurmSettings {
  std::string spool;                        // --slurm-spool DIR
  int max_parallel = 0;                     // --slurm-max-parallel P: %P on the array; 0: none
  std::vector<std::string> sbatch_options;  // --slurm-options "…", split at spaces
  std::string guk_binary;                   // what the tasks run; default: this executable
};

// This process's executable (/proc/self/exe), for the job script.
std::string SelfExecutable();

// Splits "--partition=x --time=10" at whitespace.
std::vector<std::string> SplitOptions(const std::string& text);

// Creates DIR with sweep.json, job.sh, points/ and logs/.
void WriteSpool(const std::filesystem::path& dir, const nlohmann::json& expanded_sweep,
                const std::string& guk_binary);

// sbatch --parsable --array=0-(N−1)[%P] …: the job id, or std::runtime_error with sbatch's words.
std::string SubmitArray(const std::filesystem::path& dir, std::size_t points,
                        const SlurmSettings& settings, const std::string& job_name);

enum class TaskState { kPending, kRunning };

// The array's tasks that squeue still lists (task → state); an empty map once the job has left
// the queue; nullopt (with error) when squeue itself failed.
std::optional<std::map<long, TaskState>> QueryArray(const std::string& job_id, std::string& error);

// scancel JOB; false with error when scancel failed.
bool CancelArray(const std::string& job_id, std::string& error);

// The last lines of DIR/logs/K.out, for a point that ended without a summary.
std::string LogTail(const std::filesystem::path& dir, std::size_t point);

}  // namespace guk::sweeps
