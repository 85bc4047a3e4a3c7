#pragma once

// Constraints given as data (scenario key `constraints`): what the user wrote, read by
// engine/scenario/constraints.cc and compiled by engine/user_constraints.h.

#include <optional>
#include <string>
#include <vector>

namespace guk {

enum class ConstraintKind { kEquality, kInterval, kSeparation };

// Where a constraint's rows sit in the stack: `safety` is solved first, the formation in what it
// leaves; `formation` joins level 1; `region` is the paper's level 2, in the formation's null
// space N₁.
enum class ConstraintLevel { kSafety, kFormation, kRegion };

// Which robots a per-robot constraint (interval) or a separation covers.
enum class ConstraintRobots { kAll, kFollowers, kList };

struct ConstraintConfig {
  std::string name;
  ConstraintKind kind = ConstraintKind::kInterval;
  ConstraintRobots robot_set = ConstraintRobots::kAll;
  std::vector<int> robot_list;  // kList: the ids as written
  std::string expression;       // g of an interval, φ of an equality; empty for a separation
  // Interval: outer (open) and inner (closed) bounds, nullopt where a side is unbounded.
  // Separation: outer_lo = `outer`, inner_lo = `inner` (a lower bound on pair distances).
  std::optional<double> outer_lo, outer_hi, inner_lo, inner_hi;
  double alpha = 0, beta = 0;            // equality: φ̈ = −α_c φ̇ − β_c φ
  std::optional<double> gamma1, gamma2;  // interval, separation: (48); the scenario's when unset
  ConstraintLevel level = ConstraintLevel::kRegion;
  std::string group;  // constraints of one group are active together; "" for none
  std::string path;   // JSON pointer of the constraint object

  // The robots it covers, out of `nodes` (node 0 the leader).
  std::vector<int> Robots(int nodes) const {
    std::vector<int> out;
    if (robot_set == ConstraintRobots::kList) return robot_list;
    for (int i = robot_set == ConstraintRobots::kAll ? 0 : 1; i < nodes; ++i) out.push_back(i);
    return out;
  }

  friend bool operator==(const ConstraintConfig&, const ConstraintConfig&) = default;
};

}  // namespace guk
