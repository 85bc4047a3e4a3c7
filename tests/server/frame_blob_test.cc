#include "server/storage/frame_blob.h"

#include <bit>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace guk::storage {
namespace {

std::vector<double> SpecialValues() {
  using limits = std::numeric_limits<double>;
  return {0.0,
          -0.0,
          0.1 + 0.2,
          1e-308,
          limits::denorm_min(),
          limits::min(),
          limits::max(),
          -limits::max(),
          limits::infinity(),
          -limits::infinity(),
          limits::quiet_NaN(),
          1.0 / 3.0,
          -123456.789e-12,
          5e-324};
}

TEST(FrameBlob, EveryBitPatternComesBack) {
  const std::vector<double> values = SpecialValues();
  std::vector<std::byte> blob;
  PackFrameValues(values, blob);
  ASSERT_EQ(blob.size(), 8 * values.size());
  const std::vector<double> back = UnpackFrameValues(blob.data(), blob.size());
  ASSERT_EQ(back.size(), values.size());
  for (std::size_t k = 0; k < values.size(); ++k) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back[k]), std::bit_cast<std::uint64_t>(values[k]))
        << "value " << k;
  }
}

TEST(FrameBlob, LayoutIsLittleEndianBinary64) {
  std::vector<std::byte> blob;
  PackFrameValues({1.0, -2.0}, blob);
  // 1.0 = 0x3FF0000000000000, -2.0 = 0xC000000000000000, least significant byte first.
  const std::vector<std::byte> expected = {
      std::byte{0x00}, std::byte{0x00}, std::byte{0x00}, std::byte{0x00},
      std::byte{0x00}, std::byte{0x00}, std::byte{0xF0}, std::byte{0x3F},
      std::byte{0x00}, std::byte{0x00}, std::byte{0x00}, std::byte{0x00},
      std::byte{0x00}, std::byte{0x00}, std::byte{0x00}, std::byte{0xC0}};
  EXPECT_EQ(blob, expected);
}

TEST(FrameBlob, EmptyFrameIsAnEmptyBlob) {
  std::vector<std::byte> blob = {std::byte{1}};
  PackFrameValues({}, blob);
  EXPECT_TRUE(blob.empty());
  EXPECT_TRUE(UnpackFrameValues(nullptr, 0).empty());
}

TEST(FrameBlob, SizeThatIsNotWholeDoublesIsCorrupt) {
  const std::vector<std::byte> blob(12);
  try {
    UnpackFrameValues(blob.data(), blob.size());
    FAIL() << "decoded 1.5 doubles";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "corrupt samples.data: 12 bytes is not a whole number of doubles");
  }
}

}  // namespace
}  // namespace guk::storage
