#pragma once

// samples.csv of DESIGN §5: one row per (frame, robot), numbers in shortest round-trip form.

#include <string>
#include <string_view>

#include "engine/frame.h"

namespace guk {

inline constexpr std::string_view kSamplesCsvHeader =
    "t,robot,x,y,theta,vx,vy,omega,ex,ey,etheta,e_norm,uce_r,uce_l,uci_r,uci_l,region_active";

// With `actuation.torque_limit` the rows gain the applied wheel torques at their end.
inline constexpr std::string_view kTorqueLimitCsvColumns = ",ua_r,ua_l";

// Appends a double as std::to_chars writes it (shortest form that reads back exactly).
void AppendNumber(std::string& out, double value);

// Appends the frame's rows, each ending in '\n'; `torque_limit`: with the columns of
// kTorqueLimitCsvColumns after region_active.
void AppendFrameRows(const Frame& frame, std::string& out, bool torque_limit = false);

}  // namespace guk
