#include "server/sweeps/slurm_spool.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <variant>
#include <vector>

#include "engine/scenario/json_text.h"
#include "server/sweeps/process.h"

namespace guk::sweeps {

namespace fs = std::filesystem;

namespace {

// A word for a POSIX shell: in single quotes, with ' written as '\''.
std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  out += '\'';
  return out;
}

std::string Trim(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

std::runtime_error FileError(const fs::path& path, const std::string& reason) {
  return std::runtime_error(path.string() + ": " + reason);
}

std::string Bytes(std::uint64_t n) { return std::to_string(n) + " bytes"; }

}  // namespace

SpoolFile::SpoolFile(const fs::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC);
  if (fd_ < 0) {
    const int error = errno;
    throw FileError(path, error == ELOOP ? "is a symlink; the spool's files are read only as "
                                           "regular files"
                                         : std::string("cannot open: ") + std::strerror(error));
  }
  struct stat info {};
  if (::fstat(fd_, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd_);
    throw FileError(path, "is not a regular file");
  }
  size_ = static_cast<std::uint64_t>(info.st_size);
}

SpoolFile::~SpoolFile() { ::close(fd_); }

std::size_t SpoolFile::Read(char* buffer, std::size_t size) {
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, size);
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno != EINTR) throw FileError(path_, std::string("cannot read: ") + std::strerror(errno));
  }
}

void SpoolFile::Seek(std::uint64_t offset) {
  if (::lseek(fd_, static_cast<off_t>(offset), SEEK_SET) < 0) {
    throw FileError(path_, std::string("cannot seek: ") + std::strerror(errno));
  }
}

std::string ReadSpoolFile(const fs::path& path, std::size_t max_bytes) {
  SpoolFile file(path);
  if (file.size() > max_bytes) {
    throw FileError(
        path, "holds " + Bytes(file.size()) + ", more than the " + Bytes(max_bytes) + " allowed");
  }
  std::string text;
  text.reserve(static_cast<std::size_t>(file.size()));
  std::vector<char> buffer(64 * 1024);
  for (std::size_t n; (n = file.Read(buffer.data(), buffer.size())) > 0;) {
    // A file that grew since it was opened is refused at the same bound.
    if (n > max_bytes - text.size()) {
      throw FileError(path, "holds more than the " + Bytes(max_bytes) + " allowed");
    }
    text.append(buffer.data(), n);
  }
  return text;
}

nlohmann::json ReadSpoolJson(const fs::path& path, const SpoolJsonLimits& limits) {
  auto parsed = ParseJsonText(ReadSpoolFile(path, limits.max_bytes), limits.max_depth);
  if (auto* error = std::get_if<JsonTextError>(&parsed)) throw FileError(path, error->message);
  return std::get<nlohmann::json>(std::move(parsed));
}

fs::path CreateSpoolFolder(const fs::path& spool, const std::string& name) {
  fs::create_directories(spool);
  std::random_device entropy;
  std::mt19937_64 token((static_cast<std::uint64_t>(entropy()) << 32) ^
                        static_cast<std::uint64_t>(entropy()));
  std::string candidate = name;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path dir = spool / candidate;
    // mkdir(2) creates or fails: it never reuses a folder and never follows a symlink there.
    if (::mkdir(dir.c_str(), 0777) == 0) return dir;
    if (errno != EEXIST) {
      throw FileError(dir, std::string("cannot create: ") + std::strerror(errno));
    }
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(token()));
    candidate = name + "-" + hex;
  }
  throw FileError(spool / name, "no free folder name in 100 attempts");
}

std::string SelfExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("guk") : self.string();
}

std::vector<std::string> SplitOptions(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string word; in >> word;) out.push_back(word);
  return out;
}

void WriteSpool(const fs::path& dir, const nlohmann::json& expanded_sweep,
                const std::string& guk_binary) {
  // In a folder of its own (CreateSpoolFolder): points/ and logs/ are new, never an earlier
  // sweep's.
  for (const char* sub : {"points", "logs"}) {
    if (!fs::create_directory(dir / sub)) throw FileError(dir / sub, "exists already");
  }
  const fs::path sweep = dir / "sweep.json";
  {
    std::ofstream out(dir / "sweep.json.partial", std::ios::binary);
    out << expanded_sweep.dump() << '\n';
    if (!out) throw std::runtime_error("cannot write " + sweep.string());
  }
  fs::rename(dir / "sweep.json.partial", sweep);
  std::ofstream job(dir / "job.sh", std::ios::binary);
  job << "#!/bin/sh\n"
         "# One point of a guk sweep per Slurm array task (written by guk; see README, Sweeps).\n"
         "exec "
      << ShellQuote(guk_binary) << " run " << ShellQuote(sweep.string())
      << " --point \"$SLURM_ARRAY_TASK_ID\" --out " << ShellQuote((dir / "points").string())
      << "/\"$SLURM_ARRAY_TASK_ID\"\n";
  if (!job) throw std::runtime_error("cannot write " + (dir / "job.sh").string());
  job.close();
  fs::permissions(dir / "job.sh", fs::perms::owner_exec | fs::perms::group_exec,
                  fs::perm_options::add);
}

std::string SubmitArray(const fs::path& dir, std::size_t points, const SlurmSettings& settings,
                        const std::string& job_name) {
  std::string array = "--array=0-" + std::to_string(points - 1);
  if (settings.max_parallel > 0) {
    array += '%';
    array += std::to_string(settings.max_parallel);
  }
  std::vector<std::string> argv = {"sbatch",
                                   "--parsable",
                                   array,
                                   "--job-name=" + job_name,
                                   "--output=" + (dir / "logs" / "%a.out").string(),
                                   "--chdir=" + dir.string()};
  argv.insert(argv.end(), settings.sbatch_options.begin(), settings.sbatch_options.end());
  argv.push_back((dir / "job.sh").string());
  const ProcessResult r = RunProcess(argv);
  // --parsable prints "JOBID" or "JOBID;CLUSTER".
  std::string job_id = Trim(r.out);
  job_id = job_id.substr(0, job_id.find(';'));
  if (r.exit_code != 0 || job_id.empty()) {
    throw std::runtime_error("sbatch failed (exit " + std::to_string(r.exit_code) +
                             "): " + Trim(r.err.empty() ? r.out : r.err));
  }
  std::ofstream(dir / "job_id") << job_id << '\n';
  return job_id;
}

std::optional<std::map<long, TaskState>> QueryArray(const std::string& job_id, std::string& error) {
  // -r: one line per array task, pending ones too; %K the task id, %t the short state.
  const ProcessResult r = RunProcess({"squeue", "-h", "-r", "-j", job_id, "-o", "%K %t"});
  std::map<long, TaskState> tasks;
  if (r.exit_code != 0) {
    // A job that has left the queue long ago is an unknown id to squeue: nothing is queued.
    if (r.err.find("Invalid job id") != std::string::npos) return tasks;
    error = "squeue failed (exit " + std::to_string(r.exit_code) + "): " + Trim(r.err);
    return std::nullopt;
  }
  std::istringstream in(r.out);
  std::string task, state;
  while (in >> task >> state) {
    char* end = nullptr;
    const long k = std::strtol(task.c_str(), &end, 10);
    if (end == task.c_str() || *end != '\0') continue;  // "N/A": not an array task
    tasks[k] = state == "PD" || state == "CF" ? TaskState::kPending : TaskState::kRunning;
  }
  return tasks;
}

bool CancelArray(const std::string& job_id, std::string& error) {
  const ProcessResult r = RunProcess({"scancel", job_id});
  if (r.exit_code == 0) return true;
  error = "scancel failed (exit " + std::to_string(r.exit_code) + "): " + Trim(r.err);
  return false;
}

std::string LogTail(const fs::path& dir, std::size_t point) {
  const fs::path log = dir / "logs" / (std::to_string(point) + ".out");
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(log, ec))) {
    return "the task left no output (" + (dir / "logs").string() + ")";
  }
  std::string all;
  try {
    // The last 64 KiB are enough for the last 600 characters.
    constexpr std::size_t kTail = 64 * 1024;
    SpoolFile file(log);
    if (file.size() > kTail) file.Seek(file.size() - kTail);
    std::vector<char> buffer(kTail);
    for (std::size_t n; (n = file.Read(buffer.data(), buffer.size())) > 0;) {
      all.append(buffer.data(), n);
      if (all.size() > 2 * kTail) all.erase(0, all.size() - kTail);
    }
  } catch (const std::exception& e) {
    return std::string("the task's log cannot be read: ") + e.what();
  }
  all = Trim(std::move(all));
  if (all.size() > 600) {
    all.erase(0, all.size() - 600);
    all.insert(0, "...");
  }
  return all.empty() ? "the task ended without a summary and printed nothing" : all;
}

}  // namespace guk::sweeps
