// GET /api/runs/ID/samples?format=json|csv&from&to&stride and GET /api/runs/ID/events.
// The CSV is written by the same AppendFrameRows as `guk run` from the stored frames, whose
// doubles are lossless, so the two files are identical byte for byte.

#include <limits>

#include "engine/frame_fields.h"
#include "engine/scenario/error_format.h"
#include "engine/scenario/samples_csv.h"
#include "server/api/handlers.h"
#include "server/api/query.h"
#include "server/runs/frame_codec.h"

namespace guk::api {

using nlohmann::json;

namespace {

void AppendJsonRows(const storage::FrameRow& row, std::string& out, bool& first) {
  const std::size_t robots = row.values.size() / storage::kValuesPerRobot;
  for (std::size_t i = 0; i < robots; ++i) {
    out += first ? "[" : ",[";
    first = false;
    runs::AppendJsonNumber(out, row.t);
    out += ',';
    out += std::to_string(i);
    for (int c = 0; c < storage::kValuesPerRobot; ++c) {
      out += ',';
      runs::AppendJsonNumber(out, row.values[i * storage::kValuesPerRobot + c]);
    }
    out += row.region_active ? ",1]" : ",0]";
  }
}

// The text before the first row: the CSV header line, or the JSON object up to its rows.
std::string AnswerHead(bool csv) {
  std::string out;
  if (csv) {
    out.append(kSamplesCsvHeader);
    out += '\n';
    return out;
  }
  // The CSV's columns: t, robot, the frame field table's, region_active.
  out = R"({"columns":["t","robot")";
  for (const FrameField& field : kFrameFields) {
    out += ",\"";
    out.append(field.name);
    out += '"';
  }
  out += R"(,"region_active")";
  out += R"(],"rows":[)";
  return out;
}

// The state of one streamed answer, shared by its pieces (each on some pool thread, one at a
// time).
struct SamplesStream {
  const ApiContext* context;
  std::shared_ptr<const void> hold;  // the run's samples stay until the answer is sent
  storage::FrameCursor cursor;
  bool csv = false;
  std::size_t frames_per_piece = 1;
  bool started = false;
  bool first_row = true;
  bool ended = false;

  std::optional<std::string> Next() {
    if (ended) return std::nullopt;
    std::string out;
    if (!started) {
      started = true;
      out = AnswerHead(csv);
    }
    for (const storage::FrameRow& row : Reader(*context).ReadPiece(cursor, frames_per_piece)) {
      if (csv) {
        AppendFrameRows(runs::FromFrameRow(row), out);
      } else {
        AppendJsonRows(row, out, first_row);
      }
    }
    if (cursor.done()) {
      ended = true;
      if (!csv) out += "]}";
    }
    return out;
  }
};

// A piece is about this many CSV rows (~1 MiB of text); a frame is never split.
constexpr std::int64_t kRowsPerPiece = 8192;

}  // namespace

ApiResponse GetSamples(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  // Held before the run is looked up: a deletion that the lookup does not see yet waits for
  // the answer to be sent.
  std::shared_ptr<const void> hold;
  if (id && call.context.writer) hold = call.context.writer->HoldSamples(*id);
  storage::Store& store = Reader(call.context);
  auto run = id && (hold || !call.context.writer) ? store.GetRun(*id) : std::nullopt;
  if (!run) return Error(404, "not_found", "no run " + Quote(call.captures[0]), "");

  const auto format = QueryFormat(call.target);
  if (auto* error = std::get_if<ApiResponse>(&format)) return std::move(*error);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto from = QueryNumber(call.target, "from", -kInf);
  if (auto* error = std::get_if<ApiResponse>(&from)) return std::move(*error);
  auto to = QueryNumber(call.target, "to", kInf);
  if (auto* error = std::get_if<ApiResponse>(&to)) return std::move(*error);
  auto stride = QueryInteger(call.target, "stride", 1, 1, std::int64_t{1} << 40);
  if (auto* error = std::get_if<ApiResponse>(&stride)) return std::move(*error);

  // The rows of the answer, counted from the stored frames in the range before any is read,
  // whatever from and to are (from=-1e300 is the whole run, and is capped like it).
  const long s = static_cast<long>(std::get<std::int64_t>(stride));
  auto stream = std::make_shared<SamplesStream>();
  stream->context = &call.context;
  stream->hold = std::move(hold);
  stream->cursor = store.OpenFrames(*id, std::get<double>(from), std::get<double>(to), s);
  stream->csv = std::get<TableFormat>(format) == TableFormat::kCsv;
  const std::int64_t robots = std::max<std::int64_t>(run->robots, 1);
  stream->frames_per_piece =
      static_cast<std::size_t>(std::max<std::int64_t>(1, kRowsPerPiece / robots));
  const std::int64_t rows = stream->cursor.frames() * run->robots;
  if (static_cast<std::size_t>(rows) > call.context.max_sample_rows) {
    return Error(413, "too_many_samples",
                 "this answer would hold " + std::to_string(rows) + " rows, more than " +
                     std::to_string(call.context.max_sample_rows) +
                     "; ask for fewer with stride, from or to",
                 "?stride");
  }

  Streamed response;
  if (stream->csv) {
    response.content_type = "text/csv; charset=utf-8";
    response.headers.emplace_back("Content-Disposition",
                                  "attachment; filename=\"run-" + std::to_string(*id) + ".csv\"");
  }
  response.body = BodyPieces([stream] { return stream->Next(); });
  return response;
}

ApiResponse GetEvents(const Call& call) {
  const auto id = ParseId(call.captures.at(0));
  storage::Store& store = Reader(call.context);
  if (!id || !store.RunExists(*id)) {
    return Error(404, "not_found", "no run " + Quote(call.captures[0]), "");
  }
  // Paged. The body stays DESIGN §5's array; the total is a header. The
  // default page holds every event a run can keep (storage::kMaxEventsPerRun), so a client
  // that does not page still gets them all.
  auto limit =
      QueryInteger(call.target, "limit", storage::kMaxEventsPerRun, 1, storage::kMaxEventsPerRun);
  if (auto* error = std::get_if<ApiResponse>(&limit)) return std::move(*error);
  auto offset = QueryInteger(call.target, "offset", 0, 0, std::int64_t{1} << 53);
  if (auto* error = std::get_if<ApiResponse>(&offset)) return std::move(*error);
  json out = json::array();
  for (const storage::EventRow& e :
       store.ListEvents(*id, std::get<std::int64_t>(limit), std::get<std::int64_t>(offset))) {
    out.push_back({{"t", e.t}, {"cmd", e.cmd}, {"params", ParseStored(e.params)}});
  }
  ApiResponse answer = Json(200, out);
  HeadOf(answer).headers.emplace_back("X-Total-Count", std::to_string(store.CountEvents(*id)));
  return answer;
}

}  // namespace guk::api
