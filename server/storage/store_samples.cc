// Store's samples: frames appended one row each to samples, sealed in compressed blocks
// (frame_blob.h) in sample_blocks once a block's worth has come, and read from both.

#include "server/storage/store_samples.h"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace guk::storage {

namespace {

// Widens an inclusive time bound by 1e-9 s (relative above 1 s): frame times are k · dt_out
// in floating point, and a user asking for t = 0.3 means the frame stored as 0.30000000000000004.
double Widened(double bound, double direction) {
  if (std::isinf(bound)) return bound;
  return bound + direction * 1e-9 * std::max(1.0, std::abs(bound));
}

void CheckRange(double from_t, double to_t, long stride) {
  if (std::isnan(from_t) || std::isnan(to_t)) {
    throw std::invalid_argument("frame range bounds must be numbers, got NaN");
  }
  if (stride < 1) {
    throw std::invalid_argument("stride must be >= 1, got " + std::to_string(stride));
  }
}

FrameRow ReadSampleRow(const Statement& s) {
  FrameRow frame;
  frame.index = static_cast<long>(s.ColumnInt64(0));
  frame.t = s.ColumnDouble(1);
  frame.region_active = s.ColumnInt64(2) != 0;
  frame.values = UnpackFrameValues(s.ColumnBlob(3), s.ColumnBytes(3));
  return frame;
}

bool InTimes(const FrameRow& frame, const FrameCursor& cursor) {
  return frame.t >= cursor.from_t && frame.t <= cursor.to_t;
}

}  // namespace

Store::Samples::Samples(Db& db, long frames_per_block)
    : frames_per_block(std::max(1L, frames_per_block)),
      run_robots(db, "SELECT robots FROM runs WHERE id = ?1 AND deleted = 0"),
      insert_sample(db,
                    "INSERT INTO samples (run_id, frame, t, region_active, data) "
                    "VALUES (?1, ?2, ?3, ?4, ?5)"),
      add_frames(db, "UPDATE runs SET frames = frames + ?2 WHERE id = ?1"),
      tail_count(db, "SELECT COUNT(*) FROM samples WHERE run_id = ?1"),
      tail_oldest(db,
                  "SELECT frame, t, region_active, data FROM samples WHERE run_id = ?1 "
                  "ORDER BY frame LIMIT ?2"),
      delete_tail_through(db, "DELETE FROM samples WHERE run_id = ?1 AND frame <= ?2"),
      last_sealed(db, "SELECT MAX(last_frame) FROM sample_blocks WHERE run_id = ?1"),
      insert_block(db,
                   "INSERT INTO sample_blocks (run_id, first_frame, last_frame, t_first, t_last, "
                   "frames, data) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)"),
      first_blocks_in_time(db,
                           "SELECT first_frame, data FROM sample_blocks WHERE run_id = ?1 "
                           "AND t_last >= ?2 AND t_first <= ?3 ORDER BY first_frame"),
      last_blocks_in_time(db,
                          "SELECT first_frame, data FROM sample_blocks WHERE run_id = ?1 "
                          "AND t_last >= ?2 AND t_first <= ?3 ORDER BY first_frame DESC"),
      // The block holding frame ?2 (the last one starting at or before it) up to frame ?3.
      blocks_from_frame(db,
                        "SELECT first_frame, data FROM sample_blocks WHERE run_id = ?1 "
                        "AND first_frame <= ?3 AND first_frame >= COALESCE("
                        "(SELECT MAX(first_frame) FROM sample_blocks "
                        "WHERE run_id = ?1 AND first_frame <= ?2), 0) ORDER BY first_frame"),
      tail_span(db,
                "SELECT MIN(frame), MAX(frame) FROM samples "
                "WHERE run_id = ?1 AND t >= ?2 AND t <= ?3"),
      // The time index decides on (t, frame) alone; only returned rows fetch their blob.
      tail_piece(db,
                 "SELECT frame, t, region_active, data FROM samples "
                 "WHERE run_id = ?1 AND t >= ?2 AND t <= ?3 AND frame >= ?4 AND frame <= ?5 "
                 "AND (frame - ?6) % ?7 = 0 ORDER BY t, frame LIMIT ?8"),
      oldest_blocks(db,
                    "SELECT first_frame, frames FROM sample_blocks WHERE run_id = ?1 "
                    "ORDER BY first_frame LIMIT ?2"),
      delete_blocks_through(db,
                            "DELETE FROM sample_blocks WHERE run_id = ?1 AND first_frame <= ?2"),
      delete_tail_piece(db,
                        "DELETE FROM samples WHERE run_id = ?1 AND frame < "
                        "(SELECT MIN(frame) FROM samples WHERE run_id = ?1) + ?2") {}

const std::vector<FrameRow>& Store::Samples::Block(std::int64_t run_id, long first_frame,
                                                   const Statement& s, int data_column) {
  for (DecodedBlock& block : decoded) {
    if (block.run_id == run_id && block.first_frame == first_frame) return block.frames;
  }
  DecodedBlock& slot = decoded[next_slot];
  next_slot = (next_slot + 1) % decoded.size();
  slot.run_id = -1;  // not valid until decoded
  slot.frames = DecodeFrameBlock(s.ColumnBlob(data_column), s.ColumnBytes(data_column));
  slot.run_id = run_id;
  slot.first_frame = first_frame;
  return slot.frames;
}

void Store::Samples::SealBlock(std::int64_t run_id, std::span<const FrameRow> frames,
                               std::size_t values_per_frame) {
  double t_first = frames.front().t, t_last = frames.front().t;
  for (const FrameRow& frame : frames) {
    t_first = std::min(t_first, frame.t);
    t_last = std::max(t_last, frame.t);
  }
  const std::vector<std::byte> block = EncodeFrameBlock(frames, values_per_frame);
  ResetOnExit reset(insert_block);
  insert_block.BindInt64(1, run_id)
      .BindInt64(2, frames.front().index)
      .BindInt64(3, frames.back().index)
      .BindDouble(4, t_first)
      .BindDouble(5, t_last)
      .BindInt64(6, static_cast<std::int64_t>(frames.size()))
      .BindBlob(7, block.data(), block.size())
      .Run();
}

std::vector<FrameRow> Store::Samples::Tail(std::int64_t run_id, std::int64_t count) {
  std::vector<FrameRow> frames;
  ResetOnExit reset(tail_oldest);
  tail_oldest.BindInt64(1, run_id).BindInt64(2, count);
  while (tail_oldest.Step()) frames.push_back(ReadSampleRow(tail_oldest));
  return frames;
}

void Store::Samples::DeleteTailThrough(std::int64_t run_id, long last_frame) {
  ResetOnExit reset(delete_tail_through);
  delete_tail_through.BindInt64(1, run_id).BindInt64(2, last_frame).Run();
}

std::int64_t Store::Samples::SealOldest(std::int64_t run_id, std::int64_t count,
                                        std::size_t values_per_frame) {
  const std::vector<FrameRow> frames = Tail(run_id, count);
  if (frames.empty()) return 0;
  SealBlock(run_id, frames, values_per_frame);
  DeleteTailThrough(run_id, frames.back().index);
  return static_cast<std::int64_t>(frames.size());
}

void Store::Samples::InsertUnsealed(std::int64_t run_id, std::span<const FrameRow> frames) {
  for (const FrameRow& frame : frames) {
    PackFrameValues(frame.values, blob);
    ResetOnExit reset(insert_sample);
    insert_sample.BindInt64(1, run_id)
        .BindInt64(2, frame.index)
        .BindDouble(3, frame.t)
        .BindInt64(4, frame.region_active ? 1 : 0)
        .BindBlob(5, blob.data(), blob.size())
        .Run();
  }
}

long Store::Samples::FramesPerBlock(std::size_t values_per_frame) const {
  const std::size_t frame_bytes = std::max<std::size_t>(1, 8 * values_per_frame);
  return std::clamp(static_cast<long>(kMaxBlockBytes / frame_bytes), 1L, frames_per_block);
}

std::int64_t Store::Samples::TailCount(std::int64_t run_id) {
  ResetOnExit reset(tail_count);
  tail_count.BindInt64(1, run_id).Step();
  return tail_count.ColumnInt64(0);
}

void Store::AppendFrames(std::int64_t run_id, std::span<const FrameRow> frames) {
  if (frames.empty()) return;
  Samples& sm = *samples_;
  Transaction transaction(db_);
  std::int64_t robots = 0;
  {
    ResetOnExit reset(sm.run_robots);
    sm.run_robots.BindInt64(1, run_id);
    if (!sm.run_robots.Step()) throw RunNotFound(run_id);
    robots = sm.run_robots.ColumnInt64(0);
  }
  const auto expected = static_cast<std::size_t>(robots) * kValuesPerRobot;
  for (const FrameRow& frame : frames) {
    if (frame.values.size() != expected) {
      throw std::invalid_argument(
          "frame " + std::to_string(frame.index) + " of run " + std::to_string(run_id) + " has " +
          std::to_string(frame.values.size()) + " values, expected " + std::to_string(robots) +
          " robots x " + std::to_string(kValuesPerRobot) + " = " + std::to_string(expected));
    }
  }
  {
    ResetOnExit reset(sm.last_sealed);
    sm.last_sealed.BindInt64(1, run_id);
    if (sm.last_sealed.Step() && !sm.last_sealed.ColumnIsNull(0)) {
      const std::int64_t sealed = sm.last_sealed.ColumnInt64(0);
      for (const FrameRow& frame : frames) {
        if (frame.index > sealed) continue;
        throw DbError(SQLITE_CONSTRAINT_PRIMARYKEY,
                      "frame " + std::to_string(frame.index) + " of run " + std::to_string(run_id) +
                          " is at or below frame " + std::to_string(sealed) +
                          ", the last one sealed in a block",
                      sm.last_sealed.sql());
      }
    }
  }
  const std::int64_t unsealed = sm.TailCount(run_id);
  const long frames_per_block = sm.FramesPerBlock(expected);
  const auto block = static_cast<std::size_t>(frames_per_block);
  std::vector<FrameRow> tail;
  if (static_cast<std::size_t>(unsealed) + frames.size() >= block) tail = sm.Tail(run_id, unsealed);
  const bool in_order = [&] {
    long previous = tail.empty() ? std::numeric_limits<long>::min() : tail.back().index;
    for (const FrameRow& frame : frames) {
      if (frame.index <= previous) return false;
      previous = frame.index;
    }
    return true;
  }();
  if (static_cast<std::size_t>(unsealed) + frames.size() >= block && in_order) {
    // Whole blocks from the unsealed frames and the new ones, sealed without a row of their own.
    std::vector<FrameRow> pending = std::move(tail);
    pending.insert(pending.end(), frames.begin(), frames.end());
    const std::size_t sealed = pending.size() / block * block;
    for (std::size_t k = 0; k < sealed; k += block) {
      sm.SealBlock(run_id, std::span<const FrameRow>(pending).subspan(k, block), expected);
    }
    if (unsealed > 0) sm.DeleteTailThrough(run_id, pending[sealed - 1].index);
    const std::size_t first_new = std::max(static_cast<std::size_t>(unsealed), sealed);
    sm.InsertUnsealed(run_id, std::span<const FrameRow>(pending).subspan(first_new));
  } else {
    // The primary key of samples refuses an index stored twice.
    sm.InsertUnsealed(run_id, frames);
    for (std::int64_t left = unsealed + static_cast<std::int64_t>(frames.size());
         left >= frames_per_block; left -= frames_per_block) {
      sm.SealOldest(run_id, frames_per_block, expected);
    }
  }
  {
    ResetOnExit reset(sm.add_frames);
    sm.add_frames.BindInt64(1, run_id).BindInt64(2, static_cast<std::int64_t>(frames.size())).Run();
  }
  transaction.Commit();
}

std::int64_t Store::SealFrames(std::int64_t run_id) {
  Samples& sm = *samples_;
  Transaction transaction(db_);
  std::int64_t robots = 0;
  {
    ResetOnExit reset(sm.run_robots);
    sm.run_robots.BindInt64(1, run_id);
    if (!sm.run_robots.Step()) return 0;
    robots = sm.run_robots.ColumnInt64(0);
  }
  const auto values_per_frame = static_cast<std::size_t>(robots) * kValuesPerRobot;
  std::int64_t sealed = 0;
  const long frames_per_block = sm.FramesPerBlock(values_per_frame);
  while (const std::int64_t n = sm.SealOldest(run_id, frames_per_block, values_per_frame)) {
    sealed += n;
  }
  transaction.Commit();
  return sealed;
}

std::int64_t Store::DeleteSamplesPiece(std::int64_t id, std::int64_t max_frames) {
  Samples& sm = *samples_;
  // Whole blocks, oldest first, as many as fit in max_frames (at least one).
  std::int64_t frames = 0;
  std::optional<std::int64_t> through;
  {
    Statement& s = sm.oldest_blocks;
    ResetOnExit reset(s);
    s.BindInt64(1, id).BindInt64(2, std::max<std::int64_t>(1, max_frames));
    while (s.Step()) {
      const std::int64_t n = s.ColumnInt64(1);
      if (through && frames + n > max_frames) break;
      frames += n;
      through = s.ColumnInt64(0);
    }
  }
  if (through) {
    Statement& s = sm.delete_blocks_through;
    ResetOnExit reset(s);
    s.BindInt64(1, id).BindInt64(2, *through).Run();
    return frames;
  }
  Statement& s = sm.delete_tail_piece;
  ResetOnExit reset(s);
  s.BindInt64(1, id).BindInt64(2, max_frames).Run();
  return db_.Changes();
}

std::vector<FrameRow> Store::ReadFrames(std::int64_t run_id, double from_t, double to_t,
                                        long stride) {
  std::vector<FrameRow> frames;
  ForEachFrame(run_id, from_t, to_t, stride, [&frames](const FrameRow& frame) {
    frames.push_back(frame);
    return true;
  });
  return frames;
}

std::int64_t Store::ForEachFrame(std::int64_t run_id, double from_t, double to_t, long stride,
                                 const std::function<bool(const FrameRow&)>& visit) {
  CheckRange(from_t, to_t, stride);
  Transaction read(db_, TransactionKind::kDeferred);  // one snapshot for the whole range
  FrameCursor cursor = OpenFrames(run_id, from_t, to_t, stride);
  std::int64_t visited = 0;
  while (!cursor.done()) {
    for (const FrameRow& frame :
         ReadPiece(cursor, static_cast<std::size_t>(samples_->frames_per_block))) {
      ++visited;
      if (!visit(frame)) {
        read.Commit();
        return visited;
      }
    }
  }
  read.Commit();
  return visited;
}

FrameCursor Store::OpenFrames(std::int64_t run_id, double from_t, double to_t, long stride) {
  CheckRange(from_t, to_t, stride);
  Samples& sm = *samples_;
  FrameCursor cursor;
  cursor.run_id = run_id;
  cursor.from_t = Widened(from_t, -1);
  cursor.to_t = Widened(to_t, +1);
  cursor.stride = stride;
  Transaction read(db_, TransactionKind::kDeferred);
  std::optional<long> first, last;
  // The sealed frames: the first and the last in the range, from the blocks that overlap it.
  {
    Statement& s = sm.first_blocks_in_time;
    ResetOnExit reset(s);
    s.BindInt64(1, run_id).BindDouble(2, cursor.from_t).BindDouble(3, cursor.to_t);
    while (!first && s.Step()) {
      for (const FrameRow& frame : sm.Block(run_id, static_cast<long>(s.ColumnInt64(0)), s, 1)) {
        if (InTimes(frame, cursor)) {
          first = frame.index;
          break;
        }
      }
    }
  }
  if (first) {
    Statement& s = sm.last_blocks_in_time;
    ResetOnExit reset(s);
    s.BindInt64(1, run_id).BindDouble(2, cursor.from_t).BindDouble(3, cursor.to_t);
    while (!last && s.Step()) {
      const auto& block = sm.Block(run_id, static_cast<long>(s.ColumnInt64(0)), s, 1);
      for (auto it = block.rbegin(); it != block.rend(); ++it) {
        if (InTimes(*it, cursor)) {
          last = it->index;
          break;
        }
      }
    }
  }
  // The unsealed ones, all after the sealed.
  {
    Statement& s = sm.tail_span;
    ResetOnExit reset(s);
    s.BindInt64(1, run_id).BindDouble(2, cursor.from_t).BindDouble(3, cursor.to_t);
    if (s.Step() && !s.ColumnIsNull(0)) {
      const auto tail_first = static_cast<long>(s.ColumnInt64(0));
      const auto tail_last = static_cast<long>(s.ColumnInt64(1));
      first = first ? std::min(*first, tail_first) : tail_first;
      last = last ? std::max(*last, tail_last) : tail_last;
    }
  }
  read.Commit();
  if (first && last) {
    cursor.first = *first;
    cursor.last = *last;
  }
  cursor.next = cursor.first;
  cursor.next_t = cursor.from_t;
  return cursor;
}

std::vector<FrameRow> Store::ReadPiece(FrameCursor& cursor, std::size_t max_frames) {
  std::vector<FrameRow> frames;
  if (cursor.done() || max_frames == 0) return frames;
  Samples& sm = *samples_;
  Transaction read(db_, TransactionKind::kDeferred);  // the snapshot ends with this call
  // The sealed frames from cursor.next on, then the unsealed ones after them.
  {
    Statement& s = sm.blocks_from_frame;
    ResetOnExit reset(s);
    s.BindInt64(1, cursor.run_id).BindInt64(2, cursor.next).BindInt64(3, cursor.last);
    while (frames.size() < max_frames && s.Step()) {
      for (const FrameRow& frame :
           sm.Block(cursor.run_id, static_cast<long>(s.ColumnInt64(0)), s, 1)) {
        if (frames.size() == max_frames) break;
        if (frame.index < cursor.next || frame.index > cursor.last || !InTimes(frame, cursor) ||
            (frame.index - cursor.first) % cursor.stride != 0) {
          continue;
        }
        frames.push_back(frame);
      }
    }
  }
  if (frames.size() < max_frames) {
    const long next = frames.empty() ? cursor.next : frames.back().index + 1;
    const double next_t = frames.empty() ? cursor.next_t : frames.back().t;
    Statement& s = sm.tail_piece;
    ResetOnExit reset(s);
    s.BindInt64(1, cursor.run_id)
        .BindDouble(2, next_t)
        .BindDouble(3, cursor.to_t)
        .BindInt64(4, next)
        .BindInt64(5, cursor.last)
        .BindInt64(6, cursor.first)
        .BindInt64(7, cursor.stride)
        .BindInt64(8, static_cast<std::int64_t>(max_frames - frames.size()));
    while (s.Step()) frames.push_back(ReadSampleRow(s));
  }
  read.Commit();
  if (frames.size() < max_frames) {
    cursor.next = cursor.last + 1;  // the rest is gone (a deleted run) or was never there
  } else {
    cursor.next = frames.back().index + 1;
    cursor.next_t = frames.back().t;
  }
  return frames;
}

}  // namespace guk::storage
