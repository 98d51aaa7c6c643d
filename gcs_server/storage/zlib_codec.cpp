#include "gcs_server/storage/zlib_codec.h"

#include <zlib.h>

#include <limits>
#include <string>

namespace cartomatic::gcs::internal {

ZlibCompressor::ZlibCompressor(int level) : stream_(std::make_unique<z_stream>()) {
  CARTO_CHECK(level >= 0 && level <= 9);
  // Fails only for lack of memory; Compress reports it.
  initialised_ = deflateInit(stream_.get(), level) == Z_OK;
}

ZlibCompressor::~ZlibCompressor() {
  if (initialised_) deflateEnd(stream_.get());
}

Result<std::span<const uint8_t>> ZlibCompressor::Compress(std::span<const uint8_t> bytes) {
  if (!initialised_) return InternalError("zlib deflateInit failed (out of memory?)");
  CARTO_CHECK(bytes.size() <= std::numeric_limits<uInt>::max() / 2);
  z_stream& s = *stream_;
  if (deflateReset(&s) != Z_OK) return InternalError("zlib deflateReset failed");
  out_.resize(deflateBound(&s, static_cast<uLong>(bytes.size())));
  // zlib's API is not const-correct; it only reads next_in.
  s.next_in = const_cast<Bytef*>(bytes.data());
  s.avail_in = static_cast<uInt>(bytes.size());
  s.next_out = out_.data();
  s.avail_out = static_cast<uInt>(out_.size());
  // deflateBound guarantees room for the whole stream in one call.
  const int rc = deflate(&s, Z_FINISH);
  if (rc != Z_STREAM_END) {
    return InternalError(std::string("zlib deflate: ") + (s.msg ? s.msg : zError(rc)));
  }
  return std::span<const uint8_t>(out_.data(), s.total_out);
}

ZlibDecompressor::ZlibDecompressor() : stream_(std::make_unique<z_stream>()) {
  initialised_ = inflateInit(stream_.get()) == Z_OK;
}

ZlibDecompressor::~ZlibDecompressor() {
  if (initialised_) inflateEnd(stream_.get());
}

Status ZlibDecompressor::Decompress(std::span<const uint8_t> blob, std::span<uint8_t> out) {
  if (!initialised_) return InternalError("zlib inflateInit failed (out of memory?)");
  CARTO_CHECK(blob.size() <= std::numeric_limits<uInt>::max());
  CARTO_CHECK(out.size() <= std::numeric_limits<uInt>::max());
  z_stream& s = *stream_;
  if (inflateReset(&s) != Z_OK) return InternalError("zlib inflateReset failed");
  s.next_in = const_cast<Bytef*>(blob.data());
  s.avail_in = static_cast<uInt>(blob.size());
  // zlib refuses a null output buffer even when nothing is to be written.
  uint8_t no_output = 0;
  s.next_out = out.empty() ? &no_output : out.data();
  s.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&s, Z_FINISH);
  const uLong produced = s.total_out;
  if (rc == Z_STREAM_END) {
    if (produced == out.size()) return Status::Ok();
    return DataLossError("inflates to " + std::to_string(produced) + " bytes, expected " +
                         std::to_string(out.size()));
  }
  if (rc == Z_BUF_ERROR && s.avail_out == 0) {
    return DataLossError("inflates to more than the expected " + std::to_string(out.size()) +
                         " bytes");
  }
  if (rc == Z_BUF_ERROR) {
    return DataLossError("truncated zlib stream (" + std::to_string(blob.size()) + " bytes)");
  }
  return DataLossError(std::string("not a valid zlib stream (") + (s.msg ? s.msg : zError(rc)) +
                       ", " + std::to_string(blob.size()) + " bytes)");
}

std::vector<uint8_t> RangesToLittleEndian(const std::vector<uint16_t>& ranges) {
  std::vector<uint8_t> bytes(2 * ranges.size());
  for (size_t i = 0; i < ranges.size(); ++i) {
    bytes[2 * i] = static_cast<uint8_t>(ranges[i] & 0xff);
    bytes[2 * i + 1] = static_cast<uint8_t>(ranges[i] >> 8);
  }
  return bytes;
}

std::vector<uint16_t> RangesFromLittleEndian(std::span<const uint8_t> bytes) {
  CARTO_CHECK(bytes.size() % 2 == 0);
  std::vector<uint16_t> ranges(bytes.size() / 2);
  for (size_t i = 0; i < ranges.size(); ++i) {
    ranges[i] = static_cast<uint16_t>(bytes[2 * i] | (bytes[2 * i + 1] << 8));
  }
  return ranges;
}

}  // namespace cartomatic::gcs::internal
