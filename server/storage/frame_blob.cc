#include "server/storage/frame_blob.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace guk::storage {

static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559,
              "samples.data stores IEEE 754 binary64");

void PackFrameValues(const std::vector<double>& values, std::vector<std::byte>& out) {
  out.resize(values.size() * 8);
  if constexpr (std::endian::native == std::endian::little) {
    if (!values.empty()) std::memcpy(out.data(), values.data(), out.size());
  } else {
    for (std::size_t k = 0; k < values.size(); ++k) {
      const auto bits = std::bit_cast<std::uint64_t>(values[k]);
      for (int b = 0; b < 8; ++b) out[8 * k + b] = static_cast<std::byte>(bits >> (8 * b));
    }
  }
}

std::vector<double> UnpackFrameValues(const std::byte* data, std::size_t size) {
  if (size % 8 != 0) {
    throw std::runtime_error("corrupt samples.data: " + std::to_string(size) +
                             " bytes is not a whole number of doubles");
  }
  std::vector<double> values(size / 8);
  if constexpr (std::endian::native == std::endian::little) {
    if (size > 0) std::memcpy(values.data(), data, size);
  } else {
    for (std::size_t k = 0; k < values.size(); ++k) {
      std::uint64_t bits = 0;
      for (int b = 0; b < 8; ++b)
        bits |= std::to_integer<std::uint64_t>(data[8 * k + b]) << (8 * b);
      values[k] = std::bit_cast<double>(bits);
    }
  }
  return values;
}

}  // namespace guk::storage
