// An MCAP writer (issue 19 §2): schemas, channels and messages into chunks
// (optionally zstd-compressed), a Message Index per channel after each chunk,
// and a summary section (schemas, channels, statistics, chunk indexes, with
// summary offsets) so that readers seek straight to a topic or a time range.
//
// Written from the MCAP specification (foxglove/mcap,
// docs/specification/README.md, magic "\x89MCAP0\r\n"): records are opcode
// u8, length u64, content; integers little-endian; strings and byte arrays
// u32-length-prefixed; CRC-32 (zlib's) over each chunk's records, the data
// section and the summary.
//
// No file I/O: the bytes are taken as they are produced (TakeBytes), so a
// recorder streams them to a file and an export keeps them in memory.
// Not thread-safe.
#ifndef CARTOMATIC_SHARED_IO_MCAP_WRITER_H_
#define CARTOMATIC_SHARED_IO_MCAP_WRITER_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::io {

enum class McapCompression {
  kNone,
  kZstd,  // Needs libzstd at build time (McapZstdAvailable()).
};
bool McapZstdAvailable();

struct McapWriterOptions {
  McapCompression compression = McapCompression::kZstd;
  size_t chunk_size = 1 << 20;  // Uncompressed bytes of records per chunk (about).
  int zstd_level = 3;
  std::string profile;  // "" = no profile (JSON messages with JSON Schemas).
  std::string library = "cartomatic";
};

struct McapStats {
  uint64_t messages = 0;
  uint32_t chunks = 0;
  uint64_t start_ns = 0;
  uint64_t end_ns = 0;
};

class McapWriter {
 public:
  // INVALID_ARGUMENT from the first call if zstd is asked for but not built in.
  explicit McapWriter(McapWriterOptions options = {});

  // Ids from 1. The schema's data is its text (e.g. a JSON Schema).
  Result<uint16_t> AddSchema(std::string_view name, std::string_view encoding,
                             std::string_view data);
  // `schema` 0 = none. `message_encoding`: "json", ...
  Result<uint16_t> AddChannel(uint16_t schema, std::string_view topic,
                              std::string_view message_encoding,
                              const std::map<std::string, std::string>& metadata = {});
  // INVALID_ARGUMENT for an unknown channel or after Finish.
  Status AddMessage(uint16_t channel, uint64_t log_time_ns, uint64_t publish_time_ns,
                    std::string_view data);
  // Closes the last chunk and writes the data end, the summary and the
  // footer. Call once; no more records after it.
  Status Finish();

  // The bytes produced since the last call (all of the file, in order, once
  // Finish returned).
  std::string TakeBytes();
  const McapStats& stats() const { return stats_; }

 private:
  struct ChunkIndexEntry {
    uint64_t start_ns, end_ns, offset, length, index_length, compressed, uncompressed;
    std::map<uint16_t, uint64_t> index_offsets;
    std::string compression;
  };
  Status Check() const;
  void Emit(std::string_view bytes);  // Into out_, counted in the data section's CRC.
  Status FlushChunk();

  McapWriterOptions options_;
  Status init_;
  bool finished_ = false;
  std::string out_;
  uint64_t offset_ = 0;  // Bytes produced so far.
  uint32_t data_crc_ = 0;
  std::vector<std::string> schema_records_;   // For the summary.
  std::vector<std::string> channel_records_;  // For the summary.
  std::vector<uint16_t> channel_schema_;      // Index = channel id - 1.
  std::map<uint16_t, uint64_t> channel_counts_;
  // The open chunk.
  std::string chunk_;
  uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  std::vector<uint32_t> sequence_;
  std::vector<ChunkIndexEntry> chunk_indexes_;
  McapStats stats_;
};

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_MCAP_WRITER_H_
