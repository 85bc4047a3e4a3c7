#include "server/foxglove/run_export.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>

#include "engine/model.h"
#include "engine/scenario/scenario_json.h"
#include "server/runs/frame_codec.h"
#include "server/runs/run_command.h"

namespace guk::foxglove {

using nlohmann::json;

McapRunRecorder::McapRunRecorder(std::string run, const Scenario& scenario)
    : topics_(run, scenario), writer_("", "guk " GUK_VERSION) {
  std::map<std::string_view, std::uint16_t> schemas;  // by name: both scenes share one
  for (const TopicKind kind : kTopicKinds) {
    const TopicInfo topic = Topic(run, kind);
    auto [it, added] = schemas.emplace(topic.schema_name, 0);
    if (added) it->second = writer_.AddSchema(topic.schema_name, "jsonschema", topic.schema);
    channels_[kind] = writer_.AddChannel(it->second, topic.name, "json");
  }
}

void McapRunRecorder::Add(const Frame& frame) {
  const std::uint64_t ns = TimeNanoseconds(frame.t);
  for (const TopicKind kind : kTopicKinds) {
    if (kind == TopicKind::kLeaderPath && !first_) continue;
    writer_.AddMessage(channels_.at(kind), ns, topics_.Message(kind, frame));
  }
  first_ = false;
}

namespace {

// A piece is about this many bytes of the file.
constexpr std::size_t kPieceBytes = std::size_t{1} << 20;

struct ExportStream {
  const api::ApiContext* context;
  std::shared_ptr<const void> hold;  // the run's samples stay until the answer is sent
  storage::FrameCursor cursor;
  std::unique_ptr<McapRunRecorder> recorder;
  // The region each stored `set` that moved it gave, from its time on.
  std::vector<std::pair<double, std::optional<RegionConfig>>> regions;
  std::size_t next_region = 0;
  std::size_t frames_per_read = 1;
  bool ended = false;

  std::optional<std::string> Next() {
    if (ended) return std::nullopt;
    std::string out = recorder->TakeOutput();
    while (out.size() < kPieceBytes && !cursor.done()) {
      for (const storage::FrameRow& row :
           api::Reader(*context).ReadPiece(cursor, frames_per_read)) {
        // A set at t acts on the frames after t (the frame at t was made before it).
        while (next_region < regions.size() && regions[next_region].first < row.t) {
          recorder->SetRegion(regions[next_region++].second);
        }
        recorder->Add(runs::FromFrameRow(row));
      }
      out += recorder->TakeOutput();
    }
    if (cursor.done()) {
      recorder->Finish();
      out += recorder->TakeOutput();
      ended = true;
    }
    return out;
  }
};

}  // namespace

api::ApiResponse ExportMcap(const api::Call& call) {
  const auto id = api::ParseId(call.captures.at(0));
  // Held before the run is looked up, as for the samples: a deletion waits for the answer.
  std::shared_ptr<const void> hold;
  if (id && call.context.writer) hold = call.context.writer->HoldSamples(*id);
  storage::Store& store = api::Reader(call.context);
  auto run = id && (hold || !call.context.writer) ? store.GetRun(*id) : std::nullopt;
  if (!run) return api::Error(404, "not_found", "no run '" + call.captures[0] + "'", "");
  ParseResult parsed = ParseScenario(json::parse(run->scenario), call.context.limits);
  if (!parsed.scenario) {
    return api::Error(500, "internal_error",
                      "the stored scenario of run " + std::to_string(*id) + " does not parse", "");
  }

  auto stream = std::make_shared<ExportStream>();
  stream->context = &call.context;
  stream->hold = std::move(hold);
  // The region as `set` commands moved it.
  Controls controls = InitialControls(*parsed.scenario);
  for (const storage::EventRow& event : store.ListEvents(*id)) {
    if (event.cmd != "set") continue;
    auto command =
        runs::ParseCommand(json{{"cmd", "set"}, {"params", api::ParseStored(event.params)}});
    const auto* set = std::get_if<runs::RunCommand>(&command);
    if (!set || !set->region) continue;
    controls = runs::ApplySet(controls, *set);
    stream->regions.emplace_back(event.t, controls.region);
  }
  stream->recorder = std::make_unique<McapRunRecorder>(std::to_string(*id), *parsed.scenario);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  stream->cursor = store.OpenFrames(*id, -kInf, kInf, 1);
  stream->frames_per_read = static_cast<std::size_t>(
      std::max<std::int64_t>(1, 8192 / std::max<std::int64_t>(run->robots, 1)));

  api::Streamed response;
  response.content_type = "application/octet-stream";
  response.headers.emplace_back("Content-Disposition",
                                "attachment; filename=\"run-" + std::to_string(*id) + ".mcap\"");
  response.body = api::BodyPieces([stream] { return stream->Next(); });
  return response;
}

}  // namespace guk::foxglove
