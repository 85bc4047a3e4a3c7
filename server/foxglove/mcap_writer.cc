#include "server/foxglove/mcap_writer.h"

#include <algorithm>
#include <stdexcept>

namespace guk::foxglove {

namespace {

// The record opcodes of the specification.
enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);

// All integers are little-endian.
template <class T>
void Put(std::string& out, T value) {
  for (std::size_t k = 0; k < sizeof(T); ++k) {
    out += static_cast<char>(static_cast<std::uint64_t>(value) >> (8 * k) & 0xFF);
  }
}

// String and Bytes with a uint32 length prefix.
void PutString(std::string& out, std::string_view text) {
  Put(out, static_cast<std::uint32_t>(text.size()));
  out.append(text);
}

// A record: opcode, uint64 length of the content, the content.
std::string Record(std::uint8_t opcode, std::string_view content) {
  std::string out;
  out.reserve(9 + content.size());
  Put(out, opcode);
  Put(out, static_cast<std::uint64_t>(content.size()));
  out.append(content);
  return out;
}

std::uint32_t Crc32(std::string_view bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

}  // namespace

McapWriter::McapWriter(std::string_view profile, std::string_view library, std::size_t chunk_bytes)
    : chunk_bytes_(chunk_bytes) {
  Emit(kMagic);
  std::string header;
  PutString(header, profile);
  PutString(header, library);
  Emit(Record(kHeader, header));
}

void McapWriter::Emit(std::string_view bytes) {
  out_.append(bytes);
  offset_ += bytes.size();
  data_crc_.process_bytes(bytes.data(), bytes.size());
}

std::uint16_t McapWriter::AddSchema(std::string_view name, std::string_view encoding,
                                    std::string_view data) {
  if (finished_) throw std::logic_error("McapWriter: a schema after Finish");
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string content;
  Put(content, id);
  PutString(content, name);
  PutString(content, encoding);
  PutString(content, data);
  schema_records_.push_back(Record(kSchema, content));
  // Outside any chunk: a reader of the data section meets it before the messages that use it.
  FlushChunk();
  Emit(schema_records_.back());
  return id;
}

std::uint16_t McapWriter::AddChannel(std::uint16_t schema_id, std::string_view topic,
                                     std::string_view message_encoding) {
  if (finished_) throw std::logic_error("McapWriter: a channel after Finish");
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::string content;
  Put(content, id);
  Put(content, schema_id);
  PutString(content, topic);
  PutString(content, message_encoding);
  Put(content, std::uint32_t{0});  // metadata: an empty map
  channel_records_.push_back(Record(kChannel, content));
  sequence_.push_back(0);
  channel_message_counts_[id] = 0;
  FlushChunk();
  Emit(channel_records_.back());
  return id;
}

void McapWriter::AddMessage(std::uint16_t channel_id, std::uint64_t log_time,
                            std::string_view data) {
  if (finished_) throw std::logic_error("McapWriter: a message after Finish");
  if (channel_id == 0 || channel_id > sequence_.size()) {
    throw std::logic_error("McapWriter: a message on a channel never added");
  }
  std::string content;
  content.reserve(22 + data.size());
  Put(content, channel_id);
  Put(content, sequence_[channel_id - 1]++);
  Put(content, log_time);  // log_time
  Put(content, log_time);  // publish_time
  content.append(data);
  if (chunk_.empty()) {
    chunk_start_ = chunk_end_ = log_time;
  } else {
    chunk_start_ = std::min(chunk_start_, log_time);
    chunk_end_ = std::max(chunk_end_, log_time);
  }
  if (message_count_ == 0) {
    first_time_ = last_time_ = log_time;
  } else {
    first_time_ = std::min(first_time_, log_time);
    last_time_ = std::max(last_time_, log_time);
  }
  ++message_count_;
  ++channel_message_counts_[channel_id];
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  chunk_ += Record(kMessage, content);
  if (chunk_.size() >= chunk_bytes_) FlushChunk();
}

void McapWriter::FlushChunk() {
  if (chunk_.empty()) return;
  ChunkIndex index;
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.offset = offset_;
  index.records_size = chunk_.size();
  std::string content;
  content.reserve(chunk_.size() + 48);
  Put(content, chunk_start_);
  Put(content, chunk_end_);
  Put(content, static_cast<std::uint64_t>(chunk_.size()));  // uncompressed_size
  Put(content, Crc32(chunk_));                              // uncompressed_crc
  PutString(content, "");                                   // compression: none
  Put(content, static_cast<std::uint64_t>(chunk_.size()));  // records, uint64 length-prefixed
  content += chunk_;
  const std::string chunk = Record(kChunk, content);
  index.length = chunk.size();
  Emit(chunk);
  // One message index per channel of the chunk, right after it.
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel_id, entries] : chunk_index_) {
    std::string entry;
    Put(entry, channel_id);
    Put(entry, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, at] : entries) {
      Put(entry, time);
      Put(entry, at);
    }
    index.message_index_offsets[channel_id] = offset_;
    Emit(Record(kMessageIndex, entry));
  }
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::Finish() {
  if (finished_) return;
  FlushChunk();
  finished_ = true;
  // Data end: the CRC of every byte before it, the leading magic included.
  std::string data_end;
  Put(data_end, data_crc_.checksum());
  Emit(Record(kDataEnd, data_end));

  // The summary: one group of records per opcode, each named by a summary offset.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t opcode, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = summary_start + summary.size();
    for (const std::string& record : records) summary += record;
    groups.push_back({opcode, start, summary_start + summary.size() - start});
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);

  std::string statistics;
  Put(statistics, message_count_);
  Put(statistics, static_cast<std::uint16_t>(schema_records_.size()));
  Put(statistics, static_cast<std::uint32_t>(channel_records_.size()));
  Put(statistics, std::uint32_t{0});  // attachments
  Put(statistics, std::uint32_t{0});  // metadata
  Put(statistics, static_cast<std::uint32_t>(chunk_indexes_.size()));
  Put(statistics, first_time_);
  Put(statistics, last_time_);
  Put(statistics, static_cast<std::uint32_t>(channel_message_counts_.size() * 10));
  for (const auto& [channel_id, count] : channel_message_counts_) {
    Put(statistics, channel_id);
    Put(statistics, count);
  }
  group(kStatistics, {Record(kStatistics, statistics)});

  std::vector<std::string> chunk_index_records;
  for (const ChunkIndex& index : chunk_indexes_) {
    std::string content;
    Put(content, index.start_time);
    Put(content, index.end_time);
    Put(content, index.offset);
    Put(content, index.length);
    Put(content, static_cast<std::uint32_t>(index.message_index_offsets.size() * 10));
    for (const auto& [channel_id, at] : index.message_index_offsets) {
      Put(content, channel_id);
      Put(content, at);
    }
    Put(content, index.message_index_length);
    PutString(content, "");            // compression
    Put(content, index.records_size);  // compressed_size
    Put(content, index.records_size);  // uncompressed_size
    chunk_index_records.push_back(Record(kChunkIndex, content));
  }
  group(kChunkIndex, chunk_index_records);

  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const Group& g : groups) {
    std::string content;
    Put(content, g.opcode);
    Put(content, g.start);
    Put(content, g.length);
    summary += Record(kSummaryOffset, content);
  }
  // The footer's CRC covers the summary, the summary offsets and the footer up to the CRC.
  std::string footer;
  Put(footer, summary_start);
  Put(footer, summary_offset_start);
  std::string footer_record = Record(kFooter, footer + std::string(4, '\0'));
  footer_record.resize(footer_record.size() - 4);
  boost::crc_32_type summary_crc;
  summary_crc.process_bytes(summary.data(), summary.size());
  summary_crc.process_bytes(footer_record.data(), footer_record.size());
  Put(footer_record, summary_crc.checksum());
  Emit(summary);
  Emit(footer_record);
  Emit(kMagic);
}

std::string McapWriter::TakeOutput() {
  std::string out;
  out.swap(out_);
  return out;
}

}  // namespace guk::foxglove
