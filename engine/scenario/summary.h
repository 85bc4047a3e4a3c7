#pragma once

// summary.json of DESIGN §5 for a finished (or stopped) simulation.

#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/simulation.h"

namespace guk {

nlohmann::json SummaryJson(const Simulation& simulation, const Diagnostics& diagnostics);

}  // namespace guk
