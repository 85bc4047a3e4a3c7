#pragma once

// A sweep on Slurm: its spool folder (shared by the login node and the compute nodes) and the
// Slurm commands that run it as one job array.
//   DIR/sweep.json         the sweep with every point written out (what the tasks expand)
//   DIR/job.sh             one array task: guk run DIR/sweep.json --point K --out DIR/points/K
//   DIR/points/K/          samples.csv and summary.json of point K
//   DIR/logs/K.out         the task's stdout and stderr
//   DIR/job_id             the Slurm job id
// What the spool holds is read as untrusted input: anyone who can write to the shared file
// system can put anything there, so every file goes through SpoolFile (a regular file, never
// followed through a symlink, never blocking on a FIFO or a device) and a read is bounded.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace guk::sweeps {

// The limits on a JSON file of the spool (summary.json, sweep.json): a request body's (the
// defaults of --max-body and --max-json-depth).
struct SpoolJsonLimits {
  std::size_t max_bytes = std::size_t{16} << 20;
  int max_depth = 64;
};

// sweep.json has every point written out, so it may be larger than the request that made it:
// a random study of 10⁵ points displacing 50 followers is about 200 MB.
inline constexpr std::size_t kMaxSweepJsonBytes = std::size_t{256} << 20;

struct SlurmSettings {
  std::string spool;                        // --slurm-spool DIR
  int max_parallel = 0;                     // --slurm-max-parallel P: %P on the array; 0: none
  std::vector<std::string> sbatch_options;  // --slurm-options "…", split at spaces
  std::string guk_binary;                   // what the tasks run; default: this executable
  SpoolJsonLimits json;                     // --max-body, --max-json-depth
};

// A file of the spool, open for reading: opened with O_NOFOLLOW (a symlink is refused) and
// O_NONBLOCK (a FIFO or a device does not block the open), and refused unless fstat says it is
// a regular file. Throws std::runtime_error naming the file and the reason.
class SpoolFile {
 public:
  explicit SpoolFile(const std::filesystem::path& path);
  ~SpoolFile();
  SpoolFile(const SpoolFile&) = delete;
  SpoolFile& operator=(const SpoolFile&) = delete;

  // Up to size bytes; 0 at the end of the file.
  std::size_t Read(char* buffer, std::size_t size);
  void Seek(std::uint64_t offset);              // from the start
  std::uint64_t size() const { return size_; }  // when it was opened
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// The whole file; std::runtime_error when it is not a regular file or holds more than max_bytes.
std::string ReadSpoolFile(const std::filesystem::path& path, std::size_t max_bytes);

// A JSON file read and parsed as a request body is (ParseJsonText): at most limits.max_bytes,
// nested at most limits.max_depth deep. std::runtime_error "FILE: line L, column C: …".
nlohmann::json ReadSpoolJson(const std::filesystem::path& path, const SpoolJsonLimits& limits);

// Creates SPOOL/NAME, or SPOOL/NAME-TOKEN (a random token) when something is there already (a
// folder of another sweep, a file, a symlink): the sweep's folder is always new and its own,
// never an earlier one whose points would be taken for this sweep's. Returns the folder.
std::filesystem::path CreateSpoolFolder(const std::filesystem::path& spool,
                                        const std::string& name);

// This process's executable (/proc/self/exe), for the job script.
std::string SelfExecutable();

// Splits "--partition=x --time=10" at whitespace.
std::vector<std::string> SplitOptions(const std::string& text);

// Fills DIR (new and empty: CreateSpoolFolder) with sweep.json, job.sh, points/ and logs/.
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
