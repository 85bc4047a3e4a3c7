// Api::PrepareStream and Api::LiveHello: the `hello` of a viewer joining /api/runs/ID/stream
// (DESIGN §4, §5): the run, its scenario and diagnostics, and where to fetch the frames so far;
// then either the run to follow live or, for a finished run, its `end`.

#include "engine/diagnostics.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/samples_csv.h"
#include "server/api/api_common.h"
#include "server/storage/stored_summary.h"

namespace guk::api {

using nlohmann::json;

namespace {

runs::Message Share(const json& message) {
  return std::make_shared<const std::string>(
      message.dump(-1, ' ', false, json::error_handler_t::replace));
}

// `to` is the t of the last frame the history holds, exactly as stored (shortest round-trip
// form), so the samples answer ends at that frame and not one later.
json History(std::int64_t id, long frames, std::optional<double> to) {
  if (frames == 0) return {{"frames", 0}, {"t", nullptr}, {"samples_url", nullptr}};
  std::string url = "/api/runs/" + std::to_string(id) + "/samples?format=json";
  if (to) {
    url += "&to=";
    AppendNumber(url, *to);
  }
  return {{"frames", frames}, {"t", to ? json(*to) : json(nullptr)}, {"samples_url", url}};
}

}  // namespace

std::optional<StreamStart> Api::PrepareStream(std::int64_t run_id, int fps) const {
  StreamStart out;
  out.active = context_.manager->Find(run_id);
  auto row = Reader(context_).GetRun(run_id);
  if (!row) return std::nullopt;
  json run = RunJson(*row, false, context_);
  run.erase("summary");
  json hello = {
      {"type", "hello"}, {"run", run}, {"fps", fps}, {"scenario", ParseStored(row->scenario)}};
  if (out.active) {
    hello["diagnostics"] = ToJson(*out.active->Diagnostics());
    out.hello_base = std::move(hello);
    return out;
  }
  const json summary = storage::ServedSummary(ParseStored(row->summary), row->status);
  if (summary.is_object() && summary.contains("diagnostics")) {
    hello["diagnostics"] = summary["diagnostics"];
  } else {
    hello["diagnostics"] = ToJson(Diagnose(hello["scenario"], context_.limits));
  }
  hello["history"] = History(run_id, row->frames, std::nullopt);
  hello["controls"] = nullptr;
  out.end = Share({{"type", "end"},
                   {"status", storage::RunStatusName(row->status)},
                   {"summary", summary},
                   {"error", row->error ? json(*row->error) : json()}});
  out.hello = Share(hello);
  return out;
}

void Api::LiveHello(const StreamStart& start, const runs::ViewerJoin& join, const Executor& where,
                    std::function<void(runs::Message hello)> done) const {
  json hello = start.hello_base;
  const runs::RunSnapshot& s = *join.snapshot;
  hello["run"]["status"] = storage::RunStatusName(s.status);
  hello["run"]["live"] = {
      {"t", s.t}, {"frames", s.frames}, {"speed", s.speed}, {"viewers", s.viewers}};
  hello["controls"] = s.controls ? *s.controls : json();
  hello["speed"] = s.speed;
  if (join.finished) {
    const long frames = s.frames;
    hello["history"] = History(start.active->id(), frames, std::nullopt);
  } else {
    hello["history"] = History(start.active->id(), join.history_frames, join.history_t);
  }
  // Sent once the frames the join handed to the writer can be fetched.
  context_.writer->AfterQueued(where,
                               [hello = Share(hello), done = std::move(done)] { done(hello); });
}

}  // namespace guk::api
