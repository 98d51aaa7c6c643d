#include "shared/io/line_reader.h"

#include <unistd.h>

#include <algorithm>

#include "shared/io/file_util.h"

namespace cartomatic::io {

LineRead ReadLineBounded(std::istream& in, size_t max_line_bytes, std::string* line) {
  line->clear();
  std::streambuf* buffer = in.rdbuf();
  if (buffer == nullptr || !in.good()) return LineRead::kEnd;
  using Traits = std::streambuf::traits_type;
  while (true) {
    const Traits::int_type c = buffer->sbumpc();
    if (Traits::eq_int_type(c, Traits::eof())) {
      in.setstate(std::ios::eofbit);
      return line->empty() ? LineRead::kEnd : LineRead::kLine;
    }
    if (Traits::to_char_type(c) == '\n') return LineRead::kLine;
    if (line->size() >= max_line_bytes) return LineRead::kTooLong;
    line->push_back(Traits::to_char_type(c));
  }
}

Result<std::unique_ptr<GzFileStreamBuf>> GzFileStreamBuf::Open(const std::string& path,
                                                               size_t max_bytes) {
  Result<ReadOnlyFile> file = OpenRegularFile(path, max_bytes);
  if (!file.ok()) return file.status();
  const int fd = file->Release();
  gzFile gz = gzdopen(fd, "rb");
  if (gz == nullptr) {
    ::close(fd);
    return UnavailableError(path + ": cannot open");
  }
  return std::unique_ptr<GzFileStreamBuf>(new GzFileStreamBuf(gz, path, max_bytes));
}

GzFileStreamBuf::~GzFileStreamBuf() { gzclose(file_); }

GzFileStreamBuf::int_type GzFileStreamBuf::underflow() {
  if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
  if (!error_.ok()) return traits_type::eof();
  if (total_ >= max_bytes_) {
    // One byte more tells a file of exactly max_bytes from a longer one.
    char probe = 0;
    if (gzread(file_, &probe, 1) > 0) {
      error_ = OutOfRangeError(path_ + ": more than " + std::to_string(max_bytes_) +
                               " bytes of (decompressed) data, the limit for a log");
    }
    return traits_type::eof();
  }
  const size_t want = std::min(buffer_.size(), max_bytes_ - total_);
  const int n = gzread(file_, buffer_.data(), static_cast<unsigned>(want));
  if (n <= 0) {
    int code = Z_OK;
    const char* message = gzerror(file_, &code);
    if (n < 0 || code != Z_OK) {
      error_ = DataLossError(
          path_ + ": corrupt or truncated gzip data: " + (message ? message : "gzip error"));
    }
    return traits_type::eof();
  }
  total_ += static_cast<size_t>(n);
  setg(buffer_.data(), buffer_.data(), buffer_.data() + n);
  return traits_type::to_int_type(*gptr());
}

}  // namespace cartomatic::io
