#include "server/sweeps/slurm_spool.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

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

}  // namespace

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
  fs::create_directories(dir / "points");
  fs::create_directories(dir / "logs");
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
  std::ifstream in(dir / "logs" / (std::to_string(point) + ".out"), std::ios::binary);
  if (!in) return "the task left no output (" + (dir / "logs").string() + ")";
  std::ostringstream text;
  text << in.rdbuf();
  std::string all = Trim(text.str());
  if (all.size() > 600) {
    all.erase(0, all.size() - 600);
    all.insert(0, "...");
  }
  return all.empty() ? "the task ended without a summary and printed nothing" : all;
}

}  // namespace guk::sweeps
