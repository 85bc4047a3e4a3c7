#include "server/storage/frame_blob.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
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

// Frames whose values are every special double and random bit patterns, with gaps in the
// indices and the region switching on and off.
std::vector<FrameRow> OddFrames(std::size_t values_per_frame) {
  std::mt19937_64 rng(7);
  const std::vector<double> special = SpecialValues();
  std::vector<FrameRow> frames;
  long index = 3;
  for (int k = 0; k < 40; ++k) {
    FrameRow& frame = frames.emplace_back();
    frame.index = index;
    index += 1 + k % 3;
    frame.t = k == 5 ? -0.0 : 0.1 * static_cast<double>(frame.index);
    frame.region_active = k % 7 < 3;
    for (std::size_t j = 0; j < values_per_frame; ++j) {
      frame.values.push_back((j + k) % 2 == 0 ? special[(j + k) % special.size()]
                                              : std::bit_cast<double>(rng()));
    }
  }
  return frames;
}

void ExpectSameFrames(const std::vector<FrameRow>& back, const std::vector<FrameRow>& frames) {
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(back[i].index, frames[i].index) << "frame " << i;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back[i].t), std::bit_cast<std::uint64_t>(frames[i].t));
    EXPECT_EQ(back[i].region_active, frames[i].region_active) << "frame " << i;
    ASSERT_EQ(back[i].values.size(), frames[i].values.size());
    for (std::size_t j = 0; j < frames[i].values.size(); ++j) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(back[i].values[j]),
                std::bit_cast<std::uint64_t>(frames[i].values[j]))
          << "frame " << i << ", value " << j;
    }
  }
}

TEST(FrameBlock, EveryBitPatternIndexAndFlagComesBack) {
  const std::vector<FrameRow> frames = OddFrames(3 * kValuesPerRobot);
  const std::vector<std::byte> block = EncodeFrameBlock(frames, 3 * kValuesPerRobot);
  ExpectSameFrames(DecodeFrameBlock(block.data(), block.size()), frames);
}

TEST(FrameBlock, ASmoothTrajectoryTakesUnderTwoThirdsOfItsDoubles) {
  // Robot-like columns: slow sines and a constant zero column, 512 frames at dt = 0.1.
  std::vector<FrameRow> frames;
  for (long k = 0; k < 512; ++k) {
    FrameRow& frame = frames.emplace_back();
    frame.index = k;
    frame.t = 0.1 * static_cast<double>(k);
    for (int j = 0; j < kValuesPerRobot; ++j) {
      frame.values.push_back(j == 0 ? 0.0 : std::sin(frame.t / (j + 1)) * j);
    }
  }
  const std::vector<std::byte> block = EncodeFrameBlock(frames, kValuesPerRobot);
  const std::size_t raw = frames.size() * (kValuesPerRobot + 2) * 8;
  EXPECT_LT(block.size() * 3, raw * 2) << block.size() << " bytes for " << raw;
  ExpectSameFrames(DecodeFrameBlock(block.data(), block.size()), frames);
}

TEST(FrameBlock, TheBlockNamesItsFormatAndVersion) {
  const std::vector<FrameRow> frames = OddFrames(kValuesPerRobot);
  std::vector<std::byte> block = EncodeFrameBlock(frames, kValuesPerRobot);
  ASSERT_GE(block.size(), 16u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(block.data()), 4), "GUKB");
  EXPECT_EQ(std::to_integer<int>(block[4]), kFrameBlockVersion);
  block[4] = std::byte{2};
  try {
    DecodeFrameBlock(block.data(), block.size());
    FAIL() << "read a block of version 2";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(),
                 "corrupt sample block: version 2, this build reads version 1; use a newer guk");
  }
}

TEST(FrameBlock, BytesThatAreNoBlockAreCorrupt) {
  // A per-frame blob is no block.
  std::vector<std::byte> frame_blob;
  PackFrameValues(std::vector<double>(kValuesPerRobot, 1.0), frame_blob);
  try {
    DecodeFrameBlock(frame_blob.data(), frame_blob.size());
    FAIL() << "decoded a frame blob as a block";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "corrupt sample block: 112 bytes that do not begin with \"GUKB\"");
  }
  // A block cut short.
  const std::vector<FrameRow> frames = OddFrames(kValuesPerRobot);
  std::vector<std::byte> block = EncodeFrameBlock(frames, kValuesPerRobot);
  block.resize(block.size() / 2);
  EXPECT_THROW(DecodeFrameBlock(block.data(), block.size()), std::runtime_error);
}

TEST(FrameBlock, AFrameOfAnotherSizeIsRefused) {
  std::vector<FrameRow> frames = OddFrames(kValuesPerRobot);
  frames[4].values.pop_back();
  EXPECT_THROW(EncodeFrameBlock(frames, kValuesPerRobot), std::invalid_argument);
}

}  // namespace
}  // namespace guk::storage
