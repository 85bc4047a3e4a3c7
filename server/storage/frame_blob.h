#pragma once

// The samples.data format: a frame's doubles (robots × kValuesPerRobot, robot-major) as
// consecutive little-endian IEEE 754 binary64 values. Lossless: every bit pattern, -0.0,
// subnormals, infinities and NaN come back as they went in, on any host byte order.

#include <cstddef>
#include <vector>

#include "engine/frame_fields.h"

namespace guk::storage {

// Per robot, the fields of engine/frame_fields.h in its order (DESIGN §5's CSV columns after t
// and robot). A blob written before a field is appended there keeps its meaning: the table
// only ever grows at the end.
inline constexpr int kValuesPerRobot = static_cast<int>(kFrameFieldCount);

// Appends 8 × values.size() bytes to out (cleared first).
void PackFrameValues(const std::vector<double>& values, std::vector<std::byte>& out);

// Decodes size bytes; throws std::runtime_error when size is not a multiple of 8.
std::vector<double> UnpackFrameValues(const std::byte* data, std::size_t size);

}  // namespace guk::storage
