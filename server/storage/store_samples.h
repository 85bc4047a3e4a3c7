#pragma once

// Store's prepared statements for samples (store_samples.cc) and the blocks it decoded last.
// Frames live in two tables: sample_blocks (sealed, compressed, the lower frame indices) and
// samples (one row per frame, the run's frames after its last block). Every read looks at both
// in one snapshot.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "server/storage/frame_blob.h"
#include "server/storage/sqlite.h"
#include "server/storage/store.h"

namespace guk::storage {

struct Store::Samples {
  Samples(Db& db, long frames_per_block);

  long frames_per_block;
  Statement run_robots, insert_sample, add_frames, tail_count, tail_oldest, delete_tail_through,
      last_sealed, insert_block, first_blocks_in_time, last_blocks_in_time, blocks_from_frame,
      tail_span, tail_piece, oldest_blocks, delete_blocks_through, delete_tail_piece;
  std::vector<std::byte> blob;  // reused packing buffer

  // The frames of the block (run_id, first_frame), decoded from column data_column of s unless
  // one of the last two decoded was it: a block never changes once written (run ids are never
  // reused), so the pieces of one answer that fall in one block decode it once.
  const std::vector<FrameRow>& Block(std::int64_t run_id, long first_frame, const Statement& s,
                                     int data_column);
  // The frames as one block of the run.
  void SealBlock(std::int64_t run_id, std::span<const FrameRow> frames,
                 std::size_t values_per_frame);
  // The run's count oldest unsealed frames.
  std::vector<FrameRow> Tail(std::int64_t run_id, std::int64_t count);
  void DeleteTailThrough(std::int64_t run_id, long last_frame);
  // The frames one row each in samples.
  void InsertUnsealed(std::int64_t run_id, std::span<const FrameRow> frames);
  // Seals the run's count oldest unsealed frames in one block; returns how many it sealed.
  std::int64_t SealOldest(std::int64_t run_id, std::int64_t count, std::size_t values_per_frame);
  std::int64_t TailCount(std::int64_t run_id);
  // The frames of a block for frames of values_per_frame values: frames_per_block, fewer for
  // frames so large that a block would pass kMaxBlockBytes of doubles (what sealing holds in
  // memory, a few times over), at least one.
  static constexpr std::size_t kMaxBlockBytes = std::size_t{512} << 10;
  long FramesPerBlock(std::size_t values_per_frame) const;

  struct DecodedBlock {
    std::int64_t run_id = -1;
    long first_frame = -1;
    std::vector<FrameRow> frames;
  };
  std::array<DecodedBlock, 2> decoded;
  std::size_t next_slot = 0;
};

}  // namespace guk::storage
