#include "shared/io/mcap_writer.h"

#include <zlib.h>

#include <algorithm>
#include <utility>

#ifdef CARTOMATIC_HAVE_ZSTD
#include <zstd.h>
#endif

namespace cartomatic::io {
namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);

enum Op : uint8_t {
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

template <typename T>
void Put(std::string& s, T value) {
  for (size_t i = 0; i < sizeof(T); ++i) {
    s.push_back(static_cast<char>((static_cast<uint64_t>(value) >> (8 * i)) & 0xff));
  }
}
void PutString(std::string& s, std::string_view text) {
  Put<uint32_t>(s, static_cast<uint32_t>(text.size()));
  s.append(text);
}
std::string Record(uint8_t op, std::string_view content) {
  std::string r;
  r.reserve(9 + content.size());
  r.push_back(static_cast<char>(op));
  Put<uint64_t>(r, content.size());
  r.append(content);
  return r;
}
uint32_t Crc(uint32_t crc, std::string_view bytes) {
  return static_cast<uint32_t>(
      crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

}  // namespace

bool McapZstdAvailable() {
#ifdef CARTOMATIC_HAVE_ZSTD
  return true;
#else
  return false;
#endif
}

McapWriter::McapWriter(McapWriterOptions options) : options_(std::move(options)) {
  if (options_.compression == McapCompression::kZstd && !McapZstdAvailable()) {
    init_ = InvalidArgumentError("MCAP: zstd compression asked for, but built without libzstd");
  }
  if (options_.chunk_size == 0) init_ = InvalidArgumentError("MCAP: chunk_size must be > 0");
  Emit(kMagic);
  std::string header;
  PutString(header, options_.profile);
  PutString(header, options_.library);
  Emit(Record(kHeader, header));
}

Status McapWriter::Check() const {
  if (!init_.ok()) return init_;
  if (finished_) return FailedPreconditionError("MCAP: the file is finished");
  return Status::Ok();
}

void McapWriter::Emit(std::string_view bytes) {
  out_.append(bytes);
  offset_ += bytes.size();
  data_crc_ = Crc(data_crc_, bytes);
}

Result<uint16_t> McapWriter::AddSchema(std::string_view name, std::string_view encoding,
                                       std::string_view data) {
  CARTO_RETURN_IF_ERROR(Check());
  if (schema_records_.size() >= 0xfffe) return InvalidArgumentError("MCAP: too many schemas");
  const auto id = static_cast<uint16_t>(schema_records_.size() + 1);
  std::string content;
  Put<uint16_t>(content, id);
  PutString(content, name);
  PutString(content, encoding);
  PutString(content, data);
  schema_records_.push_back(Record(kSchema, content));
  Emit(schema_records_.back());
  return id;
}

Result<uint16_t> McapWriter::AddChannel(uint16_t schema, std::string_view topic,
                                        std::string_view message_encoding,
                                        const std::map<std::string, std::string>& metadata) {
  CARTO_RETURN_IF_ERROR(Check());
  if (schema > schema_records_.size()) {
    return InvalidArgumentError("MCAP: channel '" + std::string(topic) + "': no schema " +
                                std::to_string(schema));
  }
  if (channel_records_.size() >= 0xfffe) return InvalidArgumentError("MCAP: too many channels");
  const auto id = static_cast<uint16_t>(channel_records_.size() + 1);
  std::string content;
  Put<uint16_t>(content, id);
  Put<uint16_t>(content, schema);
  PutString(content, topic);
  PutString(content, message_encoding);
  std::string map;
  for (const auto& [key, value] : metadata) {
    PutString(map, key);
    PutString(map, value);
  }
  PutString(content, map);
  channel_records_.push_back(Record(kChannel, content));
  channel_schema_.push_back(schema);
  sequence_.push_back(0);
  Emit(channel_records_.back());
  return id;
}

Status McapWriter::AddMessage(uint16_t channel, uint64_t log_time_ns, uint64_t publish_time_ns,
                              std::string_view data) {
  CARTO_RETURN_IF_ERROR(Check());
  if (channel == 0 || channel > channel_records_.size()) {
    return InvalidArgumentError("MCAP: message on unknown channel " + std::to_string(channel));
  }
  if (chunk_.empty()) {
    chunk_start_ns_ = log_time_ns;
    chunk_end_ns_ = log_time_ns;
  }
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  std::string content;
  content.reserve(22 + data.size());
  Put<uint16_t>(content, channel);
  Put<uint32_t>(content, sequence_[channel - 1]++);
  Put<uint64_t>(content, log_time_ns);
  Put<uint64_t>(content, publish_time_ns);
  content.append(data);
  chunk_ += Record(kMessage, content);
  if (stats_.messages == 0) stats_.start_ns = stats_.end_ns = log_time_ns;
  stats_.start_ns = std::min(stats_.start_ns, log_time_ns);
  stats_.end_ns = std::max(stats_.end_ns, log_time_ns);
  ++stats_.messages;
  ++channel_counts_[channel];
  if (chunk_.size() >= options_.chunk_size) return FlushChunk();
  return Status::Ok();
}

Status McapWriter::FlushChunk() {
  if (chunk_.empty()) return Status::Ok();
  std::string compressed;
  std::string compression;
  if (options_.compression == McapCompression::kZstd) {
#ifdef CARTOMATIC_HAVE_ZSTD
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(),
                                   chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) {
      return InternalError(std::string("MCAP: zstd: ") + ZSTD_getErrorName(n));
    }
    compressed.resize(n);
    compression = "zstd";
#endif
  } else {
    compressed = chunk_;
  }
  std::string content;
  Put<uint64_t>(content, chunk_start_ns_);
  Put<uint64_t>(content, chunk_end_ns_);
  Put<uint64_t>(content, chunk_.size());
  Put<uint32_t>(content, Crc(0, chunk_));
  PutString(content, compression);
  Put<uint64_t>(content, compressed.size());
  content += compressed;
  ChunkIndexEntry entry{chunk_start_ns_,   chunk_end_ns_, offset_, 0,          0,
                        compressed.size(), chunk_.size(), {},      compression};
  const std::string record = Record(kChunk, content);
  entry.length = record.size();
  Emit(record);
  const uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string index;
    Put<uint16_t>(index, channel);
    Put<uint32_t>(index, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [time, offset] : entries) {
      Put<uint64_t>(index, time);
      Put<uint64_t>(index, offset);
    }
    entry.index_offsets[channel] = offset_;
    Emit(Record(kMessageIndex, index));
  }
  entry.index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(entry));
  ++stats_.chunks;
  chunk_.clear();
  chunk_index_.clear();
  return Status::Ok();
}

Status McapWriter::Finish() {
  CARTO_RETURN_IF_ERROR(Check());
  CARTO_RETURN_IF_ERROR(FlushChunk());
  finished_ = true;
  std::string data_end;
  Put<uint32_t>(data_end, data_crc_);
  Emit(Record(kDataEnd, data_end));

  // The summary: each group of records, then an offset per group.
  const uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::pair<uint8_t, std::pair<uint64_t, uint64_t>>> groups;
  auto group = [&](uint8_t op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const uint64_t start = summary_start + summary.size();
    for (const std::string& r : records) summary += r;
    groups.push_back({op, {start, summary_start + summary.size() - start}});
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  std::string statistics;
  Put<uint64_t>(statistics, stats_.messages);
  Put<uint16_t>(statistics, static_cast<uint16_t>(schema_records_.size()));
  Put<uint32_t>(statistics, static_cast<uint32_t>(channel_records_.size()));
  Put<uint32_t>(statistics, 0);  // Attachments.
  Put<uint32_t>(statistics, 0);  // Metadata.
  Put<uint32_t>(statistics, stats_.chunks);
  Put<uint64_t>(statistics, stats_.start_ns);
  Put<uint64_t>(statistics, stats_.end_ns);
  std::string counts;
  for (const auto& [channel, n] : channel_counts_) {
    Put<uint16_t>(counts, channel);
    Put<uint64_t>(counts, n);
  }
  PutString(statistics, counts);
  group(kStatistics, {Record(kStatistics, statistics)});
  std::vector<std::string> chunk_index_records;
  for (const ChunkIndexEntry& c : chunk_indexes_) {
    std::string r;
    Put<uint64_t>(r, c.start_ns);
    Put<uint64_t>(r, c.end_ns);
    Put<uint64_t>(r, c.offset);
    Put<uint64_t>(r, c.length);
    std::string offsets;
    for (const auto& [channel, offset] : c.index_offsets) {
      Put<uint16_t>(offsets, channel);
      Put<uint64_t>(offsets, offset);
    }
    PutString(r, offsets);
    Put<uint64_t>(r, c.index_length);
    PutString(r, c.compression);
    Put<uint64_t>(r, c.compressed);
    Put<uint64_t>(r, c.uncompressed);
    chunk_index_records.push_back(Record(kChunkIndex, r));
  }
  group(kChunkIndex, chunk_index_records);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [op, range] : groups) {
    std::string r;
    Put<uint8_t>(r, op);
    Put<uint64_t>(r, range.first);
    Put<uint64_t>(r, range.second);
    summary += Record(kSummaryOffset, r);
  }
  // Footer: the CRC covers the summary up to and including summary_offset_start.
  std::string footer;
  footer.push_back(static_cast<char>(kFooter));
  Put<uint64_t>(footer, 20);
  Put<uint64_t>(footer, summary.empty() ? 0 : summary_start);
  Put<uint64_t>(footer, summary_offset_start);
  const uint32_t summary_crc = Crc(Crc(0, summary), footer);
  Put<uint32_t>(footer, summary_crc);
  Emit(summary);
  Emit(footer);
  Emit(kMagic);
  return Status::Ok();
}

std::string McapWriter::TakeBytes() { return std::exchange(out_, std::string()); }

}  // namespace cartomatic::io
