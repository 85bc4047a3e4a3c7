#pragma once

// One frame in its three forms: the engine's Frame, the stored FrameRow (lossless doubles) and
// the WebSocket `frame` message of DESIGN §5. A stored frame turned back into a Frame gives the
// same CSV rows as the frame the engine computed, so `guk run` and the server write one CSV.

#include <string>

#include "engine/frame.h"
#include "server/storage/store.h"

namespace guk::runs {

storage::FrameRow ToFrameRow(const Frame& frame);
Frame FromFrameRow(const storage::FrameRow& row);

// {"type":"frame","index","t","region_active","e_norm_total","robots":[{x,y,theta,vx,vy,omega,
// e_norm,uce:[r,l],uci:[r,l]}]}; a NaN or infinite value is written as null.
std::string FrameMessage(const Frame& frame);

// Appends a double as JSON: shortest round-trip form, null when not finite.
void AppendJsonNumber(std::string& out, double value);

}  // namespace guk::runs
