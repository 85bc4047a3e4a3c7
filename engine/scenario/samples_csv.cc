#include "engine/scenario/samples_csv.h"

#include <charconv>

#include "engine/frame_fields.h"

namespace guk {

namespace {

// The header is a fixed contract (DESIGN §5) and the rows come from the field table: the two
// must name the same columns in the same order.
constexpr bool HeaderMatchesFieldTable() {
  std::string_view rest = kSamplesCsvHeader;
  const auto take = [&rest](std::string_view name) {
    if (!rest.starts_with(name)) return false;
    rest.remove_prefix(name.size());
    if (rest.empty()) return true;
    if (rest.front() != ',') return false;
    rest.remove_prefix(1);
    return true;
  };
  if (!take("t") || !take("robot")) return false;
  for (const FrameField& field : kFrameFields) {
    if (!take(field.name)) return false;
  }
  return take("region_active") && rest.empty();
}
static_assert(HeaderMatchesFieldTable(), "kSamplesCsvHeader and kFrameFields disagree");

}  // namespace

void AppendNumber(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void AppendFrameRows(const Frame& frame, std::string& out) {
  // t is the same on every row of the frame: formatted once (to_chars is most of this loop).
  char t_text[32];
  const std::size_t t_size =
      static_cast<std::size_t>(std::to_chars(t_text, t_text + sizeof t_text, frame.t).ptr - t_text);
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    out.append(t_text, t_size);
    char id[24];
    id[0] = ',';
    out.append(id, std::to_chars(id + 1, id + sizeof id, i).ptr);
    for (const FrameField& field : kFrameFields) {
      out += ',';
      AppendNumber(out, r.*field.member);
    }
    out += frame.region_active ? ",1\n" : ",0\n";
  }
}

}  // namespace guk
