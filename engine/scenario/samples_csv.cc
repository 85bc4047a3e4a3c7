#include "engine/scenario/samples_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>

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

namespace {

// std::to_chars's shortest form into [first, last): a zero is "0" or "-0" without the search
// for the shortest digits (a quarter of Fig. 3's fields are zeros: the leader's heading, the
// region torques that are off).
[[gnu::always_inline]] inline char* WriteNumber(char* first, char* last, double value) {
  if (value == 0.0) {
    if (std::signbit(value)) *first++ = '-';
    *first++ = '0';
    return first;
  }
  return std::to_chars(first, last, value).ptr;
}

}  // namespace

void AppendNumber(std::string& out, double value) {
  char buffer[32];
  out.append(buffer, WriteNumber(buffer, buffer + sizeof buffer, value));
}

void AppendFrameRows(const Frame& frame, std::string& out, bool torque_limit) {
  // t is the same on every row of the frame: formatted once (to_chars is most of this loop).
  // Each row is written into one buffer and appended whole.
  constexpr std::size_t kNumberSize = 32;  // ≥ the longest shortest form of a double (24)
  char row[(kFrameFieldTable.size() + 3) * kNumberSize];
  char* const row_end = row + sizeof row;
  char t_text[kNumberSize];
  const std::size_t t_size =
      static_cast<std::size_t>(WriteNumber(t_text, t_text + sizeof t_text, frame.t) - t_text);
  const char* const region_flag = frame.region_active ? ",1\n" : ",0\n";
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    char* p = std::copy_n(t_text, t_size, row);
    *p++ = ',';
    p = std::to_chars(p, row_end, i).ptr;
    for (const FrameField& field : kFrameFields) {
      *p++ = ',';
      p = WriteNumber(p, row_end, r.*field.member);
    }
    if (torque_limit) {
      p = std::copy_n(region_flag, 2, p);
      for (const FrameField& field : kFrameFieldTable) {
        if (!field.torque_limit_only) continue;
        *p++ = ',';
        p = WriteNumber(p, row_end, r.*field.member);
      }
      *p++ = '\n';
    } else {
      p = std::copy_n(region_flag, 3, p);
    }
    out.append(row, p);
  }
}

}  // namespace guk
