#pragma once

// An MCAP file writer (the MCAP specification, github.com/foxglove/mcap,
// docs/specification/README.md): magic, header, schemas and channels in the data section,
// messages in uncompressed chunks each followed by its message indexes, data end, then the
// summary (schemas, channels, statistics, chunk indexes), the summary offsets, the footer and the
// magic, with every CRC filled in, so that a reader finds any time through the chunk index
// without reading the data section. Debian packages no MCAP writer for C++; this file is the
// whole of ours. Chunks are not compressed: a reader needs no codec, and a run's file is
// written once and read locally.
//
// The bytes go to the caller in pieces (TakeOutput), so that a large file is never held whole.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <boost/crc.hpp>

namespace guk::foxglove {

class McapWriter {
 public:
  // Starts the file (magic and header); a chunk is closed once its records pass chunk_bytes.
  explicit McapWriter(std::string_view profile, std::string_view library,
                      std::size_t chunk_bytes = std::size_t{1} << 20);

  // Ids from 1 (0 is "no schema" in MCAP). Each is written to the data section at once and
  // repeated in the summary.
  std::uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data);
  std::uint16_t AddChannel(std::uint16_t schema_id, std::string_view topic,
                           std::string_view message_encoding);
  // log_time and publish_time in nanoseconds; the writer numbers each channel's messages.
  void AddMessage(std::uint16_t channel_id, std::uint64_t log_time, std::string_view data);
  // The last chunk, data end, summary, summary offsets, footer and magic. Nothing may be added
  // after it.
  void Finish();

  // The bytes written since the last call.
  std::string TakeOutput();
  std::uint64_t bytes_written() const { return offset_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time = 0, end_time = 0;
    std::uint64_t offset = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length = 0;
    std::uint64_t records_size = 0;
  };
  void Emit(std::string_view bytes);  // to the file: output and the data section's CRC
  void FlushChunk();

  std::size_t chunk_bytes_;
  std::string out_;           // not yet taken
  std::uint64_t offset_ = 0;  // bytes of the file so far
  boost::crc_32_type data_crc_;
  bool finished_ = false;

  std::vector<std::string> schema_records_;   // for the summary
  std::vector<std::string> channel_records_;  // for the summary
  std::vector<std::uint32_t> sequence_;       // per channel id - 1: its next sequence number
  std::map<std::uint16_t, std::uint64_t> channel_message_counts_;
  std::uint64_t message_count_ = 0;
  std::uint64_t first_time_ = 0, last_time_ = 0;
  std::vector<ChunkIndex> chunk_indexes_;

  // The open chunk: its records, and per channel the (log_time, offset in the records) of each
  // of its messages.
  std::string chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
};

}  // namespace guk::foxglove
