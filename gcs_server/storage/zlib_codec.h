// The mission store's BLOB encodings (private to gcs_server/storage): zlib
// streams (RFC 1950, with the Adler-32 check, so a damaged BLOB is detected on
// read) of the scan ranges as uint16 little-endian and of the tile cells.
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_ZLIB_CODEC_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_ZLIB_CODEC_H_

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "shared/core/status.h"

struct z_stream_s;  // zlib.h stays out of the store's headers.

namespace cartomatic::gcs::internal {

// zlib level used for every BLOB: level 1 costs a fraction of the default's
// time and loses little on these inputs (tiles are long runs of one value;
// noisy ranges compress poorly at any level). See gcs_store_bench.
inline constexpr int kBlobCompressionLevel = 1;

// Compresses one BLOB after another with one deflate state. Why a class:
// deflateInit allocates some 270 KB and clears part of it, far more work than
// compressing a 2 KB scan, so the state is reset between BLOBs instead.
// Not thread-safe; one per thread (the store's writer owns one).
class ZlibCompressor {
 public:
  explicit ZlibCompressor(int level = kBlobCompressionLevel);  // REQUIRES: 0 <= level <= 9.
  ~ZlibCompressor();
  ZlibCompressor(const ZlibCompressor&) = delete;
  ZlibCompressor& operator=(const ZlibCompressor&) = delete;

  // The zlib stream of `bytes`; the span is valid until the next call. Fails
  // only if zlib ran out of memory.
  Result<std::span<const uint8_t>> Compress(std::span<const uint8_t> bytes);

 private:
  std::unique_ptr<z_stream_s> stream_;
  bool initialised_ = false;
  std::vector<uint8_t> out_;
};

// Inflates one BLOB after another with one inflate state (its 32 KB window is
// allocated once). Not thread-safe; one per reading call.
class ZlibDecompressor {
 public:
  ZlibDecompressor();
  ~ZlibDecompressor();
  ZlibDecompressor(const ZlibDecompressor&) = delete;
  ZlibDecompressor& operator=(const ZlibDecompressor&) = delete;

  // Inflates `blob` into `out`, which must be filled exactly: a stream that
  // is damaged, truncated, or inflates to another size is DataLoss (the
  // caller adds which BLOB with Status::WithContext).
  Status Decompress(std::span<const uint8_t> blob, std::span<uint8_t> out);

 private:
  std::unique_ptr<z_stream_s> stream_;
  bool initialised_ = false;
};

// Ranges as uint16 little-endian bytes, independent of the host's byte order.
std::vector<uint8_t> RangesToLittleEndian(const std::vector<uint16_t>& ranges);
std::vector<uint16_t> RangesFromLittleEndian(std::span<const uint8_t> bytes);

}  // namespace cartomatic::gcs::internal

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_ZLIB_CODEC_H_
