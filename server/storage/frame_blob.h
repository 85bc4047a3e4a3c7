#pragma once

// How a run's samples are stored. Two formats, both lossless (every bit pattern, -0.0,
// subnormals, infinities and NaN come back as they went in, on any host byte order):
// - samples.data, one frame: its doubles (robots × kValuesPerRobot, robot-major) as consecutive
//   little-endian IEEE 754 binary64 values. The frames of a run not yet sealed in a block, and
//   every frame of a database written before blocks existed.
// - sample_blocks.data, a block of frames: a header that names the format and its version, then
//   one zstd frame of the block's columns (frame index, t, region_active, then every value),
//   each column delta coded (a value's 64 bits as an integer minus the previous frame's, modulo
//   2^64) and byte-shuffled (all first bytes of the column, then all second bytes, ...), so the
//   slowly changing sign, exponent and leading mantissa bytes of a trajectory become long runs
//   of zeros. On paper-fig6 the integer delta packs 8 % tighter than an XOR of the bits.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/frame_fields.h"

namespace guk::storage {

// Per robot, the fields of engine/frame_fields.h in its order (DESIGN §5's CSV columns after t
// and robot). A blob written before a field is appended there keeps its meaning: the table
// only ever grows at the end.
inline constexpr int kValuesPerRobot = static_cast<int>(kFrameFieldCount);

// One output frame. values: robots × kValuesPerRobot doubles, robot-major, in the order
// x y theta vx vy omega ex ey etheta e_norm uce_r uce_l uci_r uci_l (robot 0 is the leader).
struct FrameRow {
  long index = 0;  // k, the frame at t = k · dt_out
  double t = 0;
  bool region_active = false;
  std::vector<double> values;
};

// Appends 8 × values.size() bytes to out (cleared first).
void PackFrameValues(const std::vector<double>& values, std::vector<std::byte>& out);

// Decodes size bytes; throws std::runtime_error when size is not a multiple of 8.
std::vector<double> UnpackFrameValues(const std::byte* data, std::size_t size);

// A block's first bytes: "GUKB" and the version of its layout.
inline constexpr std::uint8_t kFrameBlockVersion = 1;

// The block of frames (ordered by index, each with values_per_frame values) as
// sample_blocks.data. Throws std::invalid_argument for a frame of another size.
std::vector<std::byte> EncodeFrameBlock(std::span<const FrameRow> frames,
                                        std::size_t values_per_frame);

// The frames of a block. Throws std::runtime_error, naming what is wrong, for bytes that are
// not a block of a version this build reads.
std::vector<FrameRow> DecodeFrameBlock(const std::byte* data, std::size_t size);

}  // namespace guk::storage
