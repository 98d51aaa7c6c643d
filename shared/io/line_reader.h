// Bounded line-by-line reading of log files, plain or gzip-compressed, for the
// CARMEN and Mines readers: a line longer than the cap, or more decompressed
// bytes than the file cap, stops the read with an error after at most that
// many bytes, so a small gzip holding one huge line fails fast in constant
// memory (issue 18).
#ifndef CARTOMATIC_SHARED_IO_LINE_READER_H_
#define CARTOMATIC_SHARED_IO_LINE_READER_H_

#include <zlib.h>

#include <array>
#include <cstddef>
#include <istream>
#include <memory>
#include <streambuf>
#include <string>

#include "shared/core/status.h"

namespace cartomatic::io {

inline constexpr size_t kMaxLogLineBytes = size_t{1} << 20;  // 1 MiB: ~100k beams of text.

enum class LineRead { kLine, kEnd, kTooLong };

// Reads the next '\n'-terminated line (without the '\n') into *line. kEnd at
// the end of the stream (a last line without '\n' is still a kLine); kTooLong
// as soon as the line passes max_line_bytes (the rest of it is not read).
LineRead ReadLineBounded(std::istream& in, size_t max_line_bytes, std::string* line);

// A std::streambuf over a file read through zlib, so compressed and plain logs
// (gzread passes uncompressed files through unchanged, recognised by content)
// go through the same istream parser without inflating the whole file in
// memory. The decompressed bytes are capped: past max_bytes the stream ends
// and error() says why. Not thread-safe.
class GzFileStreamBuf final : public std::streambuf {
 public:
  // Opens a regular file of at most max_bytes (compressed size) whose
  // decompressed contents are capped at max_bytes as well. Errors as
  // OpenRegularFile.
  static Result<std::unique_ptr<GzFileStreamBuf>> Open(const std::string& path, size_t max_bytes);

  ~GzFileStreamBuf() override;
  GzFileStreamBuf(const GzFileStreamBuf&) = delete;
  GzFileStreamBuf& operator=(const GzFileStreamBuf&) = delete;

  // Ok unless decompression failed, the stream ended mid-way or the cap was
  // passed (kDataLoss / kOutOfRange, naming the path).
  const Status& error() const { return error_; }

 protected:
  int_type underflow() override;

 private:
  GzFileStreamBuf(gzFile file, std::string path, size_t max_bytes)
      : file_(file), path_(std::move(path)), max_bytes_(max_bytes) {}

  gzFile file_;
  std::string path_;
  size_t max_bytes_;
  size_t total_ = 0;
  std::array<char, 1 << 16> buffer_;
  Status error_;
};

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_LINE_READER_H_
