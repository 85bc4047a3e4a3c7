#include "server/sweeps/point_import.h"

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "engine/frame_fields.h"
#include "engine/scenario/samples_csv.h"
#include "server/sweeps/slurm_tables.h"

namespace guk::sweeps {

namespace fs = std::filesystem;

namespace {

// The frame field table's columns (x … uci_l), between robot and region_active in the CSV.
constexpr std::size_t kValuesPerRobot = kFrameFieldCount;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

double ParseDouble(std::string_view cell, const fs::path& file, std::size_t line) {
  double value = 0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (ec != std::errc() || end != cell.data() + cell.size()) {
    throw std::runtime_error(file.string() + ":" + std::to_string(line) + ": '" +
                             std::string(cell) + "' is not a number");
  }
  return value;
}

}  // namespace

bool PointFinished(const fs::path& dir) { return fs::is_regular_file(dir / "summary.json"); }

PointOutput LoadPointOutput(const fs::path& dir, int expected_robots) {
  PointOutput out;
  out.summary = nlohmann::json::parse(ReadAll(dir / "summary.json"), nullptr, false);
  if (!out.summary.is_object() || !out.summary.contains("status")) {
    throw std::runtime_error((dir / "summary.json").string() + ": not a summary");
  }
  const auto status = storage::ParseRunStatus(out.summary["status"].get<std::string>());
  if (!status || !storage::IsFinished(*status)) {
    throw std::runtime_error((dir / "summary.json").string() + ": status " +
                             out.summary["status"].dump() + " is not a finished one");
  }
  out.status = *status;
  out.robots = expected_robots;

  const fs::path csv_path = dir / "samples.csv";
  const std::string csv = ReadAll(csv_path);
  std::string_view rest(csv);
  std::size_t line = 1;
  const std::size_t header_end = rest.find('\n');
  if (rest.substr(0, header_end) != kSamplesCsvHeader) {
    throw std::runtime_error(csv_path.string() + ":1: not the samples.csv header");
  }
  rest.remove_prefix(header_end + 1);
  const std::size_t columns = 2 + kValuesPerRobot + 1;
  std::vector<std::string_view> cells(columns);
  while (!rest.empty()) {
    ++line;
    const std::size_t end = rest.find('\n');
    std::string_view row = rest.substr(0, end);
    rest.remove_prefix(end == std::string_view::npos ? rest.size() : end + 1);
    for (std::size_t c = 0; c < columns; ++c) {
      const std::size_t comma = row.find(',');
      if ((comma == std::string_view::npos) != (c + 1 == columns)) {
        throw std::runtime_error(csv_path.string() + ":" + std::to_string(line) + ": expected " +
                                 std::to_string(columns) + " columns");
      }
      cells[c] = row.substr(0, comma);
      row.remove_prefix(comma == std::string_view::npos ? row.size() : comma + 1);
    }
    const double robot = ParseDouble(cells[1], csv_path, line);
    if (robot == 0) {  // the leader's row opens a frame
      storage::FrameRow frame;
      frame.index = static_cast<long>(out.frames.size());
      frame.t = ParseDouble(cells[0], csv_path, line);
      frame.region_active = cells[columns - 1] == "1";
      frame.values.reserve(kValuesPerRobot * static_cast<std::size_t>(expected_robots));
      out.frames.push_back(std::move(frame));
    } else if (out.frames.empty() ||
               robot != static_cast<double>(out.frames.back().values.size() / kValuesPerRobot)) {
      throw std::runtime_error(csv_path.string() + ":" + std::to_string(line) +
                               ": robots out of order");
    }
    for (std::size_t c = 2; c < 2 + kValuesPerRobot; ++c) {
      out.frames.back().values.push_back(ParseDouble(cells[c], csv_path, line));
    }
  }
  for (const storage::FrameRow& frame : out.frames) {
    if (frame.values.size() != kValuesPerRobot * static_cast<std::size_t>(expected_robots)) {
      throw std::runtime_error(csv_path.string() + ": frame " + std::to_string(frame.index) +
                               " has " + std::to_string(frame.values.size() / kValuesPerRobot) +
                               " robots, the scenario " + std::to_string(expected_robots));
    }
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
        run_id, output.status, output.summary.dump(),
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
  const std::span frames(output.frames);
  for (std::size_t k = 0; k < frames.size(); k += kImportBatchFrames) {
    const std::size_t n = std::min(kImportBatchFrames, frames.size() - k);
    store.AppendFrames(run_id, frames.subspan(k, n));  // a transaction of its own
    if (progress) progress(k + n);
  }
  FinishPointImport(store, sweep_id, point, run_id, output);
  return run_id;
}

ImportedPoint ImportPoint(storage::StoreWriter& writer, std::int64_t sweep_id,
                          const SweepPoint& point, const std::string& run_name,
                          const PointOutput& output, const ImportProgress& progress) {
  ImportedPoint out;
  out.run_id = writer
                   .Submit([&](storage::Store& s) {
                     return BeginPointImport(s, sweep_id, point, run_name, output);
                   })
                   .get();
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
    writer
        .Submit([&](storage::Store& s) {
          FinishPointImport(s, sweep_id, point, out.run_id, output, out.fault);
        })
        .get();
  } catch (...) {
    // Leave no half-imported run behind; the point is imported again or reported failed.
    try {
      writer.DeleteRun(out.run_id).get();
      writer
          .Submit([&](storage::Store& s) {
            DeleteSlurmImport(s.db(), sweep_id, static_cast<std::int64_t>(point.index));
          })
          .get();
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
  const auto left = writer.Submit([](storage::Store& s) { return ListSlurmImports(s.db()); }).get();
  for (const SlurmImportRow& row : left) {
    writer.DeleteRun(row.run_id).get();  // in steps, like any large deletion
    writer.Submit([row](storage::Store& s) { DeleteSlurmImport(s.db(), row.sweep_id, row.point); })
        .get();
  }
  return left.size();
}

}  // namespace guk::sweeps
