#pragma once

// Every per-robot field of a frame, once (MuJoCo's mjxmacro.h): its name, its unit and where it
// lives in RobotSample. The CSV header and rows, the stored blob, the JSON frame message and
// the binary stream all iterate this table, so a field is added here and nowhere else. The
// order is the CSV's (DESIGN §5), a fixed contract: append, never reorder.

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

#include "engine/frame.h"

namespace guk {

struct FrameField {
  std::string_view name;  // the CSV column and the stream's ?fields= name
  std::string_view unit;
  double RobotSample::*member;
  // In the JSON frame message (DESIGN §5): the key, and for a wheel pair [r, l] the slot.
  std::string_view json_key;  // empty: not in the JSON frame
  int json_slot = -1;         // -1: a plain number; 0 or 1: element of the pair json_key
  // Present only in runs with `actuation.torque_limit` (their CSV and nowhere else).
  bool torque_limit_only = false;
};

// Every field; those a run always has come first (kFrameFields).
inline constexpr std::array<FrameField, 16> kFrameFieldTable = {{
    {"x", "m", &RobotSample::x, "x", -1},
    {"y", "m", &RobotSample::y, "y", -1},
    {"theta", "rad", &RobotSample::theta, "theta", -1},
    {"vx", "m/s", &RobotSample::vx, "vx", -1},
    {"vy", "m/s", &RobotSample::vy, "vy", -1},
    {"omega", "rad/s", &RobotSample::omega, "omega", -1},
    {"ex", "m", &RobotSample::ex, "", -1},
    {"ey", "m", &RobotSample::ey, "", -1},
    {"etheta", "rad", &RobotSample::etheta, "", -1},
    {"e_norm", "m, rad", &RobotSample::e_norm, "e_norm", -1},
    {"uce_r", "N·m", &RobotSample::uce_r, "uce", 0},
    {"uce_l", "N·m", &RobotSample::uce_l, "uce", 1},
    {"uci_r", "N·m", &RobotSample::uci_r, "uci", 0},
    {"uci_l", "N·m", &RobotSample::uci_l, "uci", 1},
    {"ua_r", "N·m", &RobotSample::ua_r, "", -1, true},
    {"ua_l", "N·m", &RobotSample::ua_l, "", -1, true},
}};

// The fields every run has: the CSV of DESIGN §5, the stored blob, the JSON frame and the
// binary stream.
inline constexpr std::size_t kFrameFieldCount = 14;
inline constexpr std::span<const FrameField, kFrameFieldCount> kFrameFields(kFrameFieldTable.data(),
                                                                            kFrameFieldCount);

// The field's place in the table, or nullopt for a name it does not have.
constexpr std::optional<std::size_t> FindFrameField(std::string_view name) {
  for (std::size_t k = 0; k < kFrameFields.size(); ++k) {
    if (kFrameFields[k].name == name) return k;
  }
  return std::nullopt;
}

}  // namespace guk
