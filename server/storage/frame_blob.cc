#include "server/storage/frame_blob.h"

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>

#include <sys/mman.h>
#include <zstd.h>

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

namespace {

constexpr std::size_t kBlockHeaderBytes = 16;
constexpr std::array<char, 4> kBlockMagic = {'G', 'U', 'K', 'B'};
// Columns before the values: frame index, t, region_active.
constexpr std::size_t kLeadingColumns = 3;
// zstd's default level: about 400 MB/s to compress on one core, and decompression speed hardly
// depends on the level.
constexpr int kZstdLevel = 3;

void PutU32(std::byte* out, std::uint32_t value) {
  for (int b = 0; b < 4; ++b) out[b] = static_cast<std::byte>(value >> (8 * b));
}

std::uint32_t GetU32(const std::byte* in) {
  std::uint32_t value = 0;
  for (int b = 0; b < 4; ++b) value |= std::to_integer<std::uint32_t>(in[b]) << (8 * b);
  return value;
}

[[noreturn]] void CorruptBlock(const std::string& what) {
  throw std::runtime_error("corrupt sample block: " + what);
}

struct CompressContext {
  CompressContext() : cctx(ZSTD_createCCtx()) {}
  ~CompressContext() { ZSTD_freeCCtx(cctx); }
  ZSTD_CCtx* cctx;
};

struct DecompressContext {
  DecompressContext() : dctx(ZSTD_createDCtx()) {}
  ~DecompressContext() { ZSTD_freeDCtx(dctx); }
  ZSTD_DCtx* dctx;
};

// Scratch bytes for coding one block. Up to kReusedBytes they are the calling thread's own, kept
// between blocks (a fresh buffer is faulted in page by page each time). A larger block (one
// frame of many robots) gets its bytes from mmap, back to the kernel after it: malloc_trim never
// trims the top of a thread's arena, so a 5.6 MB frame of a 50 000-robot run coded on the writer
// thread would otherwise stay resident after every run had ended.
constexpr std::size_t kReusedBytes = std::size_t{1} << 20;

class ScratchBytes {
 public:
  ScratchBytes(std::vector<std::byte>& reused, std::size_t size) {
    if (size <= kReusedBytes) {
      reused.resize(size);
      data_ = reused.data();
      return;
    }
    void* mapped = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<std::byte*>(mapped);
    mapped_ = size;
  }
  ~ScratchBytes() {
    if (mapped_ > 0) munmap(data_, mapped_);
  }
  ScratchBytes(const ScratchBytes&) = delete;
  ScratchBytes& operator=(const ScratchBytes&) = delete;

  std::byte* data() const { return data_; }

 private:
  std::byte* data_ = nullptr;
  std::size_t mapped_ = 0;
};

}  // namespace

std::vector<std::byte> EncodeFrameBlock(std::span<const FrameRow> frames,
                                        std::size_t values_per_frame) {
  const std::size_t n = frames.size();
  const std::size_t columns = kLeadingColumns + values_per_frame;
  // Column c's word for frame i minus the previous frame's, byte b at raw[(8c + b) n + i]; every
  // byte is written below.
  const std::size_t raw_size = columns * 8 * n;
  thread_local std::vector<std::byte> reused_raw;
  const ScratchBytes raw(reused_raw, raw_size);
  std::vector<std::uint64_t> previous(columns, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const FrameRow& frame = frames[i];
    if (frame.values.size() != values_per_frame) {
      throw std::invalid_argument("frame " + std::to_string(frame.index) + " has " +
                                  std::to_string(frame.values.size()) + " values, the block " +
                                  std::to_string(values_per_frame));
    }
    for (std::size_t c = 0; c < columns; ++c) {
      std::uint64_t word = 0;
      if (c == 0) {
        word = static_cast<std::uint64_t>(static_cast<std::int64_t>(frame.index));
      } else if (c == 1) {
        word = std::bit_cast<std::uint64_t>(frame.t);
      } else if (c == 2) {
        word = frame.region_active ? 1 : 0;
      } else {
        word = std::bit_cast<std::uint64_t>(frame.values[c - kLeadingColumns]);
      }
      const std::uint64_t delta = word - previous[c];  // modulo 2^64
      previous[c] = word;
      std::byte* plane = raw.data() + 8 * c * n + i;
      for (int b = 0; b < 8; ++b) plane[b * n] = static_cast<std::byte>(delta >> (8 * b));
    }
  }

  thread_local std::vector<std::byte> reused_packed;
  const std::size_t bound = kBlockHeaderBytes + ZSTD_compressBound(raw_size);
  const ScratchBytes packed(reused_packed, bound);
  std::memcpy(packed.data(), kBlockMagic.data(), kBlockMagic.size());
  std::memset(packed.data() + kBlockMagic.size(), 0, kBlockHeaderBytes - kBlockMagic.size());
  packed.data()[4] = static_cast<std::byte>(kFrameBlockVersion);
  PutU32(packed.data() + 8, static_cast<std::uint32_t>(n));
  PutU32(packed.data() + 12, static_cast<std::uint32_t>(values_per_frame));
  thread_local CompressContext reused;
  std::optional<CompressContext> own;
  ZSTD_CCtx* cctx = raw_size <= kReusedBytes ? reused.cctx : own.emplace().cctx;
  const std::size_t size =
      ZSTD_compressCCtx(cctx, packed.data() + kBlockHeaderBytes, bound - kBlockHeaderBytes,
                        raw.data(), raw_size, kZstdLevel);
  if (ZSTD_isError(size)) {
    throw std::runtime_error(std::string("zstd cannot compress a sample block: ") +
                             ZSTD_getErrorName(size));
  }
  std::vector<std::byte> block(packed.data(), packed.data() + kBlockHeaderBytes + size);
  return block;
}

std::vector<FrameRow> DecodeFrameBlock(const std::byte* data, std::size_t size) {
  if (size < kBlockHeaderBytes || std::memcmp(data, kBlockMagic.data(), kBlockMagic.size()) != 0) {
    CorruptBlock(std::to_string(size) + " bytes that do not begin with \"GUKB\"");
  }
  const auto version = std::to_integer<int>(data[4]);
  if (version != kFrameBlockVersion) {
    CorruptBlock("version " + std::to_string(version) + ", this build reads version " +
                 std::to_string(kFrameBlockVersion) + "; use a newer guk");
  }
  const std::size_t n = GetU32(data + 8);
  const std::size_t values_per_frame = GetU32(data + 12);
  const std::size_t columns = kLeadingColumns + values_per_frame;
  const std::size_t raw_size = columns * 8 * n;
  const unsigned long long content =
      ZSTD_getFrameContentSize(data + kBlockHeaderBytes, size - kBlockHeaderBytes);
  if (content != raw_size) {
    CorruptBlock("its zstd frame holds " + std::to_string(content) + " bytes, " +
                 std::to_string(n) + " frames of " + std::to_string(values_per_frame) +
                 " values take " + std::to_string(raw_size));
  }
  thread_local std::vector<std::byte> reused_raw;
  const ScratchBytes raw(reused_raw, raw_size);
  thread_local DecompressContext context;
  const std::size_t unpacked = ZSTD_decompressDCtx(
      context.dctx, raw.data(), raw_size, data + kBlockHeaderBytes, size - kBlockHeaderBytes);
  if (ZSTD_isError(unpacked) || unpacked != raw_size) {
    CorruptBlock(ZSTD_isError(unpacked) ? ZSTD_getErrorName(unpacked) : "short zstd frame");
  }

  std::vector<FrameRow> frames(n);
  for (FrameRow& frame : frames) frame.values.resize(values_per_frame);
  for (std::size_t c = 0; c < columns; ++c) {
    const std::byte* plane = raw.data() + 8 * c * n;
    std::uint64_t word = 0;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint64_t delta = 0;
      for (int b = 0; b < 8; ++b) {
        delta |= std::to_integer<std::uint64_t>(plane[b * n + i]) << (8 * b);
      }
      word += delta;
      FrameRow& frame = frames[i];
      if (c == 0) {
        frame.index = static_cast<long>(static_cast<std::int64_t>(word));
      } else if (c == 1) {
        frame.t = std::bit_cast<double>(word);
      } else if (c == 2) {
        frame.region_active = word != 0;
      } else {
        frame.values[c - kLeadingColumns] = std::bit_cast<double>(word);
      }
    }
  }
  return frames;
}

}  // namespace guk::storage
