#pragma once

// Guards that fired during a run, recorded in the one list the caller reads (MuJoCo's
// mj_warning(d, mjWARN_…, i) into mjData's warning array): what fired, how often, and where
// first and last. A guard never changes the model; the integrator decides what to do with it.

#include <array>
#include <cstddef>

namespace guk {

enum class WarningKind {
  // While the region acts, a right-hand side evaluation saw a robot at or past the outer box:
  // ξ = tan(·) of (45) has wrapped there, so the stage is garbage and its step is refused
  // (DESIGN §2 "Numerics").
  kTanWrap,
};
inline constexpr std::size_t kWarningKinds = 1;

inline const char* WarningName(WarningKind kind) {
  switch (kind) {
    case WarningKind::kTanWrap:
      return "tan_wrap";
  }
  return "unknown";
}

struct WarningRecord {
  long count = 0;
  double first_t = 0, last_t = 0;
  int first_robot = -1, last_robot = -1;
};

class SimWarnings {
 public:
  void Record(WarningKind kind, double t, int robot) {
    WarningRecord& r = records_[static_cast<std::size_t>(kind)];
    if (r.count++ == 0) {
      r.first_t = t;
      r.first_robot = robot;
    }
    r.last_t = t;
    r.last_robot = robot;
  }
  const WarningRecord& operator[](WarningKind kind) const {
    return records_[static_cast<std::size_t>(kind)];
  }
  long count(WarningKind kind) const { return (*this)[kind].count; }

 private:
  std::array<WarningRecord, kWarningKinds> records_{};
};

}  // namespace guk
