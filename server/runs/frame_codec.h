#pragma once

// One frame in its three forms: the engine's Frame, the stored FrameRow (lossless doubles) and
// the WebSocket `frame` message of DESIGN §5. A stored frame turned back into a Frame gives the
// same CSV rows as the frame the engine computed, so `guk run` and the server write one CSV.

#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "engine/frame.h"
#include "server/storage/store.h"

namespace guk::runs {

storage::FrameRow ToFrameRow(const Frame& frame);
Frame FromFrameRow(const storage::FrameRow& row);

// {"type":"frame","index","t","region_active","e_norm_total","robots":[{x,y,theta,vx,vy,omega,
// e_norm,uce:[r,l],uci:[r,l]}]}; a NaN or infinite value is written as null. A frame of a
// scenario with `constraints` (frame.constraints, named by `constraint_names` in scenario order)
// adds "constraints_active": the names of those whose rows act, held from this frame's time.
std::string FrameMessage(const Frame& frame, const std::vector<std::string>& constraint_names = {});

// How a viewer takes frames: ?encoding=json|f32|f64 and, for the binary ones,
// ?fields=x,y,theta,e_norm (names of engine/frame_fields.h; that list is the default).
enum class StreamEncoding { kJson, kF32, kF64 };
struct StreamFormat {
  StreamEncoding encoding = StreamEncoding::kJson;
  std::uint32_t fields = 0;  // bit k: kFrameFields[k]; 0 for JSON (which has its fixed shape)
  friend bool operator==(const StreamFormat&, const StreamFormat&) = default;
  friend auto operator<=>(const StreamFormat&, const StreamFormat&) = default;
};
struct StreamFormatError {
  std::string message;
  std::string path;  // "?encoding" or "?fields"
};
std::variant<StreamFormat, StreamFormatError> ParseStreamFormat(
    const std::map<std::string, std::string>& query);

// The binary frame message (README "Binary frame stream"), all little-endian: a 40-byte
// header {u8 type = 1, u8 bytes per value (4 | 8), u8 region_active, u8 0, u32 robots,
// i64 run id, i64 frame index, f64 t, u32 field mask, u32 0}, then per set bit of the mask,
// from the lowest, one column of `robots` values (f32 or f64) of that field, then a 16-byte
// trailer {f64 min_robot_distance, i32 first, i32 second}: the frame's closest pair (∞ and −1
// with a single robot), after the columns so that the header's offsets stay as they were.
inline constexpr std::size_t kBinaryFrameHeader = 40;
inline constexpr std::size_t kBinaryFrameTrailer = 16;
std::string BinaryFrameMessage(const Frame& frame, std::int64_t run_id, const StreamFormat& format);

// The frame in the viewer's format: FrameMessage (with the constraints' names) or
// BinaryFrameMessage.
std::string EncodeFrame(const Frame& frame, std::int64_t run_id, const StreamFormat& format,
                        const std::vector<std::string>& constraint_names = {});

// Appends a double as JSON: shortest round-trip form, null when not finite.
void AppendJsonNumber(std::string& out, double value);

}  // namespace guk::runs
