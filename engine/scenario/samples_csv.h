#pragma once

// samples.csv of DESIGN §5: one row per (frame, robot), numbers in shortest round-trip form.

#include <string>
#include <string_view>
#include <vector>

#include "engine/constraint_config.h"
#include "engine/frame.h"

namespace guk {

inline constexpr std::string_view kSamplesCsvHeader =
    "t,robot,x,y,theta,vx,vy,omega,ex,ey,etheta,e_norm,uce_r,uce_l,uci_r,uci_l,region_active";

// With `actuation.torque_limit` the rows gain the applied wheel torques at their end.
inline constexpr std::string_view kTorqueLimitCsvColumns = ",ua_r,ua_l";

// With `constraints`, `guk run`'s rows gain two columns per constraint, in scenario order, after
// the others: c_NAME_active (0 or 1) and c_NAME_margin (an interval's or separation's smallest
// distance to its outer bound over its robots or pairs, positive inside) or c_NAME_abs_phi (an
// equality's |φ|), the same on every row of a frame. NAME is the constraint's name with every
// character outside [A-Za-z0-9_] replaced by '_' and, when that makes two alike, "_K" appended
// (K its index). ",c_..." for the header, empty without constraints.
std::string ConstraintCsvColumns(const std::vector<ConstraintConfig>& constraints);

// Appends a double as std::to_chars writes it (shortest form that reads back exactly).
void AppendNumber(std::string& out, double value);

// Appends the frame's rows, each ending in '\n'; `torque_limit`: with the columns of
// kTorqueLimitCsvColumns after region_active; `constraint_columns`: then the frame's
// frame.constraints as ConstraintCsvColumns names them.
void AppendFrameRows(const Frame& frame, std::string& out, bool torque_limit = false,
                     bool constraint_columns = false);

}  // namespace guk
