#include "engine/scenario/samples_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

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

std::string ConstraintCsvColumns(const std::vector<ConstraintConfig>& constraints) {
  std::string out;
  std::set<std::string> taken;
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    std::string name = constraints[k].name;
    for (char& ch : name) {
      const bool word = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') ||
                        (ch >= '0' && ch <= '9') || ch == '_';
      if (!word) ch = '_';
    }
    if (!taken.insert(name).second) {
      name.append(1, '_').append(std::to_string(k));
      taken.insert(name);
    }
    const bool equality = constraints[k].kind == ConstraintKind::kEquality;
    out.append(",c_").append(name).append("_active,c_").append(name);
    out.append(equality ? "_abs_phi" : "_margin");
  }
  return out;
}

void AppendNumber(std::string& out, double value) {
  char buffer[32];
  out.append(buffer, WriteNumber(buffer, buffer + sizeof buffer, value));
}

void AppendFrameRows(const Frame& frame, std::string& out, bool torque_limit,
                     bool constraint_columns) {
  // t is the same on every row of the frame: formatted once (to_chars is most of this loop).
  // Each row is written into one buffer and appended whole.
  constexpr std::size_t kNumberSize = 32;  // ≥ the longest shortest form of a double (24)
  char row[(kFrameFieldTable.size() + 3) * kNumberSize];
  char* const row_end = row + sizeof row;
  char t_text[kNumberSize];
  const std::size_t t_size =
      static_cast<std::size_t>(WriteNumber(t_text, t_text + sizeof t_text, frame.t) - t_text);
  const char* const region_flag = frame.region_active ? ",1" : ",0";
  // The constraints' cells are the frame's, formatted once with the row's newline.
  std::string constraint_cells;
  if (constraint_columns) {
    for (const ConstraintSample& c : frame.constraints) {
      constraint_cells += c.active ? ",1," : ",0,";
      AppendNumber(constraint_cells, c.value);
    }
    constraint_cells += '\n';
  }
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    char* p = std::copy_n(t_text, t_size, row);
    *p++ = ',';
    p = std::to_chars(p, row_end, i).ptr;
    for (const FrameField& field : kFrameFields) {
      *p++ = ',';
      p = WriteNumber(p, row_end, r.*field.member);
    }
    p = std::copy_n(region_flag, 2, p);
    if (torque_limit) {
      for (const FrameField& field : kFrameFieldTable) {
        if (!field.torque_limit_only) continue;
        *p++ = ',';
        p = WriteNumber(p, row_end, r.*field.member);
      }
    }
    if (constraint_columns) {
      out.append(row, p);
      out.append(constraint_cells);
    } else {
      *p++ = '\n';
      out.append(row, p);
    }
  }
}

}  // namespace guk
