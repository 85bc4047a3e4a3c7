#include "server/sweeps/point_import.h"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "engine/frame_clock.h"
#include "engine/frame_fields.h"
#include "engine/scenario/samples_csv.h"
#include "engine/simulation.h"
#include "server/storage/stored_summary.h"
#include "server/storage/write_and_wait.h"
#include "server/sweeps/slurm_tables.h"

namespace guk::sweeps {

namespace fs = std::filesystem;

namespace {

using nlohmann::json;

// The frame field table's columns (x … uci_l), between robot and region_active in the CSV.
constexpr std::size_t kValuesPerRobot = kFrameFieldCount;
constexpr std::size_t kColumns = 2 + kValuesPerRobot + 1;
// A cell and the comma or newline after it: a double's shortest round-trip form is at most 24
// characters ("-2.2250738585072014e-308"), a robot index fewer.
constexpr std::size_t kMaxCellBytes = 25;
constexpr std::size_t kMaxRowBytes = kColumns * kMaxCellBytes;
constexpr std::size_t kChunkBytes = 64 * 1024;

std::runtime_error AtLine(const fs::path& file, std::size_t line, const std::string& what) {
  return std::runtime_error(file.string() + ":" + std::to_string(line) + ": " + what);
}

std::runtime_error AtPointer(const fs::path& file, const std::string& pointer,
                             const std::string& what) {
  return std::runtime_error(file.string() + " at " + pointer + ": " + what);
}

std::string Number(double value) {
  std::string text;
  AppendNumber(text, value);
  return text;
}

// The member of summary.json the import relies on, of the type it needs.
const json& Member(const json& summary, const fs::path& file, const char* name,
                   bool (json::*is_type)() const noexcept, const char* type) {
  const auto it = summary.find(name);
  if (it == summary.end()) throw AtPointer(file, std::string("/") + name, "missing");
  if (!((*it).*is_type)()) {
    throw AtPointer(file, std::string("/") + name,
                    std::string("must be ") + type + ", got " + it->type_name());
  }
  return *it;
}

// samples.csv, line by line, as the output of one scenario (LoadPointOutput).
class SamplesReader {
 public:
  SamplesReader(const fs::path& file, const Scenario& scenario,
                std::vector<storage::FrameRow>& frames)
      : file_(file),
        clock_(scenario.sim),
        max_frames_(scenario.frame_count()),
        robots_(static_cast<std::size_t>(scenario.nodes())),
        frames_(frames) {}

  void Line(std::string_view row) {
    ++line_;
    if (line_ == 1) {
      if (row != kSamplesCsvHeader) throw AtLine(file_, line_, "not the samples.csv header");
      return;
    }
    std::array<std::string_view, kColumns> cells;
    for (std::size_t c = 0; c < kColumns; ++c) {
      const std::size_t comma = row.find(',');
      if ((comma == std::string_view::npos) != (c + 1 == kColumns)) {
        throw AtLine(file_, line_, "expected " + std::to_string(kColumns) + " columns");
      }
      cells[c] = row.substr(0, comma);
      row.remove_prefix(comma == std::string_view::npos ? row.size() : comma + 1);
    }
    std::size_t robot = 0;
    const auto [end, ec] =
        std::from_chars(cells[1].data(), cells[1].data() + cells[1].size(), robot);
    if (ec != std::errc() || end != cells[1].data() + cells[1].size() || robot >= robots_) {
      throw AtLine(file_, line_,
                   "robot '" + std::string(cells[1]) + "' is not one of the scenario's " +
                       std::to_string(robots_) + " (0 to " + std::to_string(robots_ - 1) + ")");
    }
    const double t = Finite(cells[0], "t");
    const std::string_view region = cells[kColumns - 1];
    if (region != "0" && region != "1") {
      throw AtLine(file_, line_, "region_active '" + std::string(region) + "' is not 0 or 1");
    }
    if (robot == 0) {  // the leader's row opens a frame
      EndFrame();
      const long index = static_cast<long>(frames_.size());
      if (index >= max_frames_) {
        throw AtLine(file_, line_,
                     "more frames than the " + std::to_string(max_frames_) +
                         " the scenario makes (t_end / dt_out + 1)");
      }
      if (t != clock_.FrameTime(index)) {
        throw AtLine(file_, line_,
                     "t = " + Number(t) + ", but the scenario's frame " + std::to_string(index) +
                         " is at t = " + Number(clock_.FrameTime(index)));
      }
      storage::FrameRow frame;
      frame.index = index;
      frame.t = t;
      frame.region_active = region == "1";
      frame.values.reserve(kValuesPerRobot * robots_);
      frames_.push_back(std::move(frame));
    } else if (frames_.empty() || robot != frames_.back().values.size() / kValuesPerRobot) {
      throw AtLine(file_, line_, "robots out of order");
    } else if (t != frames_.back().t || (region == "1") != frames_.back().region_active) {
      throw AtLine(file_, line_, "t or region_active differs from the leader's row of the frame");
    }
    for (std::size_t c = 2; c < 2 + kValuesPerRobot; ++c) {
      frames_.back().values.push_back(Finite(cells[c], kFrameFields[c - 2].name));
    }
  }

  void End() {
    if (line_ == 0) throw AtLine(file_, 1, "empty, not even the samples.csv header");
    EndFrame();
    if (frames_.empty()) throw AtLine(file_, line_, "no frame");
  }

  std::size_t line() const { return line_; }

 private:
  double Finite(std::string_view cell, std::string_view column) const {
    double value = 0;
    const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
    if (ec != std::errc() || end != cell.data() + cell.size()) {
      throw AtLine(file_, line_,
                   std::string(column) + " '" + std::string(cell) + "' is not a number");
    }
    if (!std::isfinite(value)) {
      throw AtLine(file_, line_,
                   std::string(column) + " '" + std::string(cell) + "' is not a finite number");
    }
    return value;
  }

  // The frame being read has every robot of the scenario.
  void EndFrame() const {
    if (frames_.empty()) return;
    const std::size_t n = frames_.back().values.size() / kValuesPerRobot;
    if (n != robots_) {
      throw AtLine(file_, line_,
                   "frame " + std::to_string(frames_.back().index) + " has " + std::to_string(n) +
                       " robots, the scenario " + std::to_string(robots_));
    }
  }

  const fs::path& file_;
  FrameClock clock_;
  long max_frames_;
  std::size_t robots_;
  std::vector<storage::FrameRow>& frames_;
  std::size_t line_ = 0;
};

}  // namespace

bool PointFinished(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(dir, ec))) return false;
  const fs::file_status summary = fs::symlink_status(dir / "summary.json", ec);
  return fs::exists(summary) && !fs::is_symlink(summary);
}

std::uint64_t MaxSamplesCsvBytes(const Scenario& scenario) {
  const double bytes = static_cast<double>(kSamplesCsvHeader.size() + 1) +
                       static_cast<double>(scenario.frame_count()) *
                           static_cast<double>(scenario.nodes()) * kMaxRowBytes;
  return bytes >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max()
                         : static_cast<std::uint64_t>(bytes);
}

PointOutput LoadPointOutput(const fs::path& dir, const Scenario& scenario,
                            const SpoolJsonLimits& limits) {
  PointOutput out;
  out.robots = scenario.nodes();
  const fs::path summary_path = dir / "summary.json";
  out.summary = ReadSpoolJson(summary_path, limits);
  if (!out.summary.is_object()) {
    throw std::runtime_error(summary_path.string() + ": not a summary (a JSON object), got " +
                             std::string(out.summary.type_name()));
  }
  const json& status_name =
      Member(out.summary, summary_path, "status", &json::is_string, "a string");
  const auto status = storage::ParseRunStatus(status_name.get<std::string>());
  if (!status || !storage::IsFinished(*status)) {
    throw AtPointer(summary_path, "/status", status_name.dump() + " is not a finished status");
  }
  out.status = *status;
  const json& frames =
      Member(out.summary, summary_path, "frames", &json::is_number_integer, "an integer");
  const json& t_end = Member(out.summary, summary_path, "t_end", &json::is_number, "a number");
  if (const auto it = out.summary.find("error");
      it != out.summary.end() && !it->is_null() && !it->is_string()) {
    throw AtPointer(summary_path, "/error",
                    std::string("must be a string or null, got ") + it->type_name());
  }
  if (const auto it = out.summary.find("engine_version");
      it != out.summary.end() && !it->is_string()) {
    throw AtPointer(summary_path, "/engine_version",
                    std::string("must be a string, got ") + it->type_name());
  }

  const fs::path csv_path = dir / "samples.csv";
  SpoolFile csv(csv_path);
  const std::uint64_t max_bytes = MaxSamplesCsvBytes(scenario);
  const auto too_large = [&] {
    return std::runtime_error(csv_path.string() + ": more than the " + std::to_string(max_bytes) +
                              " bytes that the scenario's " +
                              std::to_string(scenario.frame_count()) + " frames of " +
                              std::to_string(scenario.nodes()) + " robots can take");
  };
  if (csv.size() > max_bytes) throw too_large();
  SamplesReader reader(csv_path, scenario, out.frames);
  std::string pending;
  std::vector<char> chunk(kChunkBytes);
  std::uint64_t read = 0;
  for (std::size_t n; (n = csv.Read(chunk.data(), chunk.size())) > 0;) {
    read += n;
    if (read > max_bytes) throw too_large();
    pending.append(chunk.data(), n);
    std::size_t start = 0;
    for (std::size_t end; (end = pending.find('\n', start)) != std::string::npos; start = end + 1) {
      reader.Line(std::string_view(pending).substr(start, end - start));
    }
    pending.erase(0, start);
    if (pending.size() > kMaxRowBytes + kSamplesCsvHeader.size()) {
      throw AtLine(csv_path, reader.line() + 1, "a line longer than a samples.csv row can be");
    }
  }
  if (!pending.empty()) {
    throw AtLine(csv_path, reader.line() + 1, "the last line does not end in a newline");
  }
  reader.End();

  // Frame 0 is the scenario's initial state and what the control law makes of it at t = 0: a
  // point run with other gains, initial conditions or formation starts otherwise.
  const Frame initial = Simulation(scenario).frame();
  const storage::FrameRow& first = out.frames.front();
  for (std::size_t i = 0; i < initial.robots.size(); ++i) {
    for (std::size_t f = 0; f < kValuesPerRobot; ++f) {
      const double expected = initial.robots[i].*kFrameFields[f].member;
      const double value = first.values[i * kValuesPerRobot + f];
      if (value != expected) {
        throw AtLine(csv_path, 2 + i,
                     std::string(kFrameFields[f].name) + " = " + Number(value) +
                         " at t = 0, but the point's scenario starts at " + Number(expected));
      }
    }
  }
  if (first.region_active != initial.region_active) {
    throw AtLine(csv_path, 2, "region_active at t = 0 is not the point's scenario's");
  }

  const auto count = static_cast<long>(out.frames.size());
  if (out.status == storage::RunStatus::kCompleted && count != scenario.frame_count()) {
    throw std::runtime_error(csv_path.string() + ": " + std::to_string(count) +
                             " frames of a completed run, the scenario makes " +
                             std::to_string(scenario.frame_count()));
  }
  if (frames.get<std::int64_t>() != count) {
    throw AtPointer(summary_path, "/frames",
                    frames.dump() + ", but samples.csv holds " + std::to_string(count));
  }
  if (t_end.get<double>() != out.frames.back().t) {
    throw AtPointer(summary_path, "/t_end",
                    t_end.dump() + ", but the last frame of samples.csv is at t = " +
                        Number(out.frames.back().t));
  }
  return out;
}

std::int64_t BeginPointImport(storage::Store& store, std::int64_t sweep_id, const SweepPoint& point,
                              const std::string& run_name, const PointOutput& output) {
  storage::Transaction transaction(store.db());
  storage::NewRun row;
  row.sweep_id = sweep_id;
  row.sweep_point = static_cast<std::int64_t>(point.index);
  row.name = run_name;
  row.mode = storage::RunMode::kBatch;
  row.status = storage::RunStatus::kRunning;
  row.scenario = point.document.dump();
  row.engine_version = output.summary.value("engine_version", std::string(GUK_VERSION));
  row.robots = output.robots;
  const std::int64_t run_id = store.CreateRun(row);
  InsertSlurmImport(store.db(), {sweep_id, static_cast<std::int64_t>(point.index), run_id});
  transaction.Commit();
  return run_id;
}

void FinishPointImport(storage::Store& store, std::int64_t sweep_id, const SweepPoint& point,
                       std::int64_t run_id, const PointOutput& output,
                       const std::optional<std::string>& fault) {
  storage::Transaction transaction(store.db());
  const auto index = static_cast<std::int64_t>(point.index);
  if (fault) {
    // As StoreWriter::FinishRun ends a local run whose frames could not all be stored.
    store.FinishRun(run_id, storage::RunStatus::kFailed, std::nullopt, "storage: " + *fault);
    InsertSlurmPoint(store.db(), {sweep_id, index, run_id, "failed", "storage: " + *fault});
  } else {
    const auto error = output.summary.value("error", nlohmann::json(nullptr));
    // False when the run was deleted meanwhile: the point is done, its run simply gone.
    store.FinishRun(
        run_id, output.status, storage::StoredSummary(output.summary),
        error.is_string() ? std::optional<std::string>(error.get<std::string>()) : std::nullopt);
    InsertSlurmPoint(store.db(), {sweep_id, index, run_id, "done", ""});
  }
  DeleteSlurmImport(store.db(), sweep_id, index);
  transaction.Commit();
}

std::int64_t StorePoint(storage::Store& store, std::int64_t sweep_id, const SweepPoint& point,
                        const std::string& run_name, const PointOutput& output,
                        const ImportProgress& progress) {
  const std::int64_t run_id = BeginPointImport(store, sweep_id, point, run_name, output);
  try {
    const std::span frames(output.frames);
    for (std::size_t k = 0; k < frames.size(); k += kImportBatchFrames) {
      const std::size_t n = std::min(kImportBatchFrames, frames.size() - k);
      store.AppendFrames(run_id, frames.subspan(k, n));  // a transaction of its own
      if (progress) progress(k + n);
    }
    FinishPointImport(store, sweep_id, point, run_id, output);
  } catch (...) {
    // As ImportPoint: no half-imported run is left behind.
    try {
      storage::Transaction transaction(store.db());
      store.DeleteRun(run_id);
      DeleteSlurmImport(store.db(), sweep_id, static_cast<std::int64_t>(point.index));
      transaction.Commit();
    } catch (...) {
    }
    throw;
  }
  return run_id;
}

ImportedPoint ImportPoint(storage::StoreWriter& writer, std::int64_t sweep_id,
                          const SweepPoint& point, const std::string& run_name,
                          const PointOutput& output, const ImportProgress& progress) {
  ImportedPoint out;
  out.run_id = storage::SubmitAndWait(writer, [&](storage::Store& s) {
    return BeginPointImport(s, sweep_id, point, run_name, output);
  });
  try {
    for (std::size_t k = 0; k < output.frames.size(); k += kImportBatchFrames) {
      const std::size_t n = std::min(kImportBatchFrames, output.frames.size() - k);
      const auto first = output.frames.begin() + static_cast<std::ptrdiff_t>(k);
      writer.AppendFrames(out.run_id, std::vector<storage::FrameRow>(
                                          first, first + static_cast<std::ptrdiff_t>(n)));
      // Wait for the batch to commit before queuing the next one: a write another producer
      // queues meanwhile then goes before the rest of this point, not after all of it.
      writer.Flush();
      if (progress) progress(k + n);
    }
    out.fault = writer.RunFault(out.run_id);
    storage::SubmitAndWait(writer, [&](storage::Store& s) {
      FinishPointImport(s, sweep_id, point, out.run_id, output, out.fault);
    });
  } catch (...) {
    // Leave no half-imported run behind; the point is imported again or reported failed.
    try {
      storage::DeleteRunAndWait(writer, out.run_id);
      storage::SubmitAndWait(writer, [&](storage::Store& s) {
        DeleteSlurmImport(s.db(), sweep_id, static_cast<std::int64_t>(point.index));
      });
    } catch (...) {
    }
    throw;
  }
  return out;
}

std::size_t DropUnfinishedImports(storage::Store& store) {
  const auto left = ListSlurmImports(store.db());
  for (const SlurmImportRow& row : left) {
    storage::Transaction transaction(store.db());
    store.DeleteRun(row.run_id);  // false when it is gone already
    DeleteSlurmImport(store.db(), row.sweep_id, row.point);
    transaction.Commit();
  }
  return left.size();
}

std::size_t DropUnfinishedImports(storage::StoreWriter& writer) {
  const auto left =
      storage::SubmitAndWait(writer, [](storage::Store& s) { return ListSlurmImports(s.db()); });
  for (const SlurmImportRow& row : left) {
    storage::DeleteRunAndWait(writer, row.run_id);  // in steps, like any large deletion
    storage::SubmitAndWait(
        writer, [row](storage::Store& s) { DeleteSlurmImport(s.db(), row.sweep_id, row.point); });
  }
  return left.size();
}

}  // namespace guk::sweeps
