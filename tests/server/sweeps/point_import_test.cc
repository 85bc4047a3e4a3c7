// Importing a point that ran elsewhere (server/sweeps/point_import.h): the frames go in a batch
// per transaction, so a large point never holds the single writer for the whole of it, another
// producer's write goes in between, the stored frames are exactly the ones read, and an import
// cut short is dropped and done again.

#include "server/sweeps/point_import.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <stdexcept>

#include <gtest/gtest.h>
#include <boost/asio/thread_pool.hpp>

#include "server/storage/write_and_wait.h"
#include "server/sweeps/slurm_tables.h"
#include "tests/server/temp_db.h"

namespace guk::sweeps {
namespace {

using nlohmann::json;
using storage::FrameRow;
using storage::Store;

// The sweep row the runs belong to (runs.sweep_id is a foreign key).
std::int64_t MakeSweep(Store& store) {
  return store.CreateSweep("imports", R"({"version": 1})", "[]");
}

SweepPoint OnePoint() {
  const json sweep = json::parse(R"json({
    "kind": "sweep", "name": "imports",
    "scenario": {
      "version": 1, "name": "small",
      "robots": {"initial": [{"x": 0, "y": 0}, {"x": 1, "y": 1}]},
      "topology": {"leader": [{"to": 1, "weight": 1}]},
      "leader": {"q": ["0.2*t", "0", "0"]},
      "formation": {"h": [["2*cos(t)", "2*sin(t)", "t"]]},
      "gains": {"alpha": 2, "beta": 1},
      "sim": {"t_end": 130, "dt_out": 0.1}
    },
    "points": [{"alpha": 3}]
  })json");
  const SweepPlan plan = PlanSweep(sweep, [](const std::string&) { return std::nullopt; });
  EXPECT_TRUE(plan.errors.empty());
  PointResult point = MakePoint(plan, 0, PointParameters(plan, 0));
  EXPECT_TRUE(point.point.has_value());
  return std::move(*point.point);
}

// 1301 frames of two robots: three batches, the last one short. Values with all their bits.
PointOutput Output() {
  PointOutput out;
  out.robots = 2;
  out.summary = {{"status", "completed"}, {"frames", 1301}};
  for (long k = 0; k <= 1300; ++k) {
    FrameRow frame;
    frame.index = k;
    frame.t = static_cast<double>(k) * 0.1;
    frame.region_active = k % 3 == 0;
    for (int j = 0; j < 28; ++j) frame.values.push_back(std::sin(0.37 * k + j) * 1e3 / (j + 1));
    out.frames.push_back(std::move(frame));
  }
  return out;
}

void ExpectStoredExactly(Store& store, std::int64_t run_id, const PointOutput& output) {
  const std::vector<FrameRow> stored = store.ReadFrames(run_id);
  ASSERT_EQ(stored.size(), output.frames.size());
  for (std::size_t k = 0; k < stored.size(); ++k) {
    ASSERT_EQ(stored[k].index, output.frames[k].index);
    ASSERT_EQ(stored[k].t, output.frames[k].t);
    ASSERT_EQ(stored[k].region_active, output.frames[k].region_active);
    ASSERT_EQ(stored[k].values, output.frames[k].values) << "frame " << k;
  }
}

TEST(PointImportTest, AWriterImportCommitsABatchAtATimeAndOtherWritesGoBetween) {
  storage::TempDb db;
  storage::StoreWriter writer(db.path());
  const std::int64_t sweep_id =
      storage::SubmitAndWait(writer, [](Store& s) { return MakeSweep(s); });
  const SweepPoint point = OnePoint();
  const PointOutput output = Output();

  std::vector<std::size_t> progress;
  std::vector<std::int64_t> visible;     // frames a second connection saw at each step
  boost::asio::thread_pool handlers(1);  // where the other write's completion handler runs
  bool other_done_before_the_end = false;
  const auto run_id = [&] {
    return ImportPoint(writer, sweep_id, point, "imports alpha=3", output, [&](std::size_t stored) {
      progress.push_back(stored);
      Store reader(db.path());
      const auto runs = reader.ListRuns(-1, 0);
      visible.push_back(runs.runs.empty() ? -1 : runs.runs.front().frames);
      if (progress.size() == 1) {
        // Another producer's write, queued after the first batch has committed.
        writer.Submit([](Store& s) { return s.CreateScenario("meanwhile", R"({"version": 1})"); },
                      handlers.get_executor(), [](std::exception_ptr, std::int64_t) {});
      } else if (progress.size() == 2) {
        const auto scenarios = reader.ListScenarios();
        other_done_before_the_end =
            std::ranges::any_of(scenarios, [](const auto& row) { return row.name == "meanwhile"; });
      }
    });
  }();
  EXPECT_FALSE(run_id.fault.has_value());
  EXPECT_EQ(progress, (std::vector<std::size_t>{512, 1024, 1301}));
  // Each batch was committed on its own: the run held exactly that many frames.
  EXPECT_EQ(visible, (std::vector<std::int64_t>{512, 1024, 1301}));
  EXPECT_TRUE(other_done_before_the_end) << "the other write waited for the whole point";

  writer.Flush();
  Store store(db.path());
  ExpectStoredExactly(store, run_id.run_id, output);
  const auto run = store.GetRun(run_id.run_id);
  ASSERT_TRUE(run.has_value());
  EXPECT_EQ(run->status, storage::RunStatus::kCompleted);
  EXPECT_EQ(run->sweep_id, sweep_id);
  EXPECT_EQ(json::parse(run->scenario), point.document);
  const auto points = ListSlurmPoints(store.db(), sweep_id);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].state, "done");
  EXPECT_EQ(points[0].run_id, run_id.run_id);
  EXPECT_TRUE(ListSlurmImports(store.db()).empty());
}

TEST(PointImportTest, AnImportCutShortIsDroppedAndTheNextImportIsWhole) {
  storage::TempDb db;
  const SweepPoint point = OnePoint();
  const PointOutput output = Output();
  std::int64_t partial = 0;
  std::int64_t sweep_id = 0;
  {
    Store store(db.path());
    sweep_id = MakeSweep(store);
    // What a `guk import` killed after its first batch leaves: the run begun, one batch stored.
    const std::int64_t begun = BeginPointImport(store, sweep_id, point, "imports alpha=3", output);
    store.AppendFrames(begun, std::span(output.frames).first(kImportBatchFrames));
    const auto left = ListSlurmImports(store.db());
    ASSERT_EQ(left.size(), 1u);
    partial = left[0].run_id;
    EXPECT_EQ(store.GetRun(partial)->frames, 512);  // that batch was committed
    EXPECT_TRUE(ListSlurmPoints(store.db(), sweep_id).empty());
  }
  {
    // The server picks it up: the partial run goes, the point imports again from the start.
    storage::StoreWriter writer(db.path());
    EXPECT_EQ(DropUnfinishedImports(writer), 1u);
    writer.Flush();
    const ImportedPoint again = ImportPoint(writer, sweep_id, point, "imports alpha=3", output);
    writer.Flush();
    Store store(db.path());
    EXPECT_FALSE(store.GetRun(partial).has_value());
    EXPECT_TRUE(ListSlurmImports(store.db()).empty());
    ExpectStoredExactly(store, again.run_id, output);
    EXPECT_EQ(store.CountRuns(), 1);
  }
  {
    Store store(db.path());
    EXPECT_EQ(DropUnfinishedImports(store), 0u);
  }
}

TEST(PointImportTest, AnImportThatFailsLeavesNoRunBehind) {
  storage::TempDb db;
  Store store(db.path());
  const std::int64_t sweep_id = MakeSweep(store);
  // A batch that cannot be stored (a full disk, say) after the first one.
  EXPECT_THROW(StorePoint(store, sweep_id, OnePoint(), "imports alpha=3", Output(),
                          [](std::size_t stored) {
                            if (stored == kImportBatchFrames) throw std::runtime_error("disk full");
                          }),
               std::runtime_error);
  EXPECT_EQ(store.CountRuns(), 0);
  EXPECT_TRUE(ListSlurmImports(store.db()).empty());
}

TEST(PointImportTest, GukImportStoresABatchPerTransaction) {
  storage::TempDb db;
  Store store(db.path());
  const std::int64_t sweep_id = MakeSweep(store);
  const PointOutput output = Output();
  std::vector<std::int64_t> visible;
  const std::int64_t run_id =
      StorePoint(store, sweep_id, OnePoint(), "imports alpha=3", output, [&](std::size_t) {
        Store reader(db.path());
        visible.push_back(reader.ListRuns(-1, 0).runs.front().frames);
      });
  EXPECT_EQ(visible, (std::vector<std::int64_t>{512, 1024, 1301}));
  ExpectStoredExactly(store, run_id, output);
  EXPECT_EQ(ListSlurmPoints(store.db(), sweep_id).at(0).state, "done");
}

}  // namespace
}  // namespace guk::sweeps
