#include "shared/io/zip_archive.h"

#include <zlib.h>

#include <ctime>
#include <limits>

namespace cartomatic::io {
namespace {

void Put16(std::string* out, uint16_t v) {
  out->push_back(static_cast<char>(v & 0xff));
  out->push_back(static_cast<char>(v >> 8));
}

void Put32(std::string* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// Raw deflate (no zlib header), as ZIP method 8 wants it. Empty on failure.
std::string Deflate(std::string_view data) {
  z_stream z{};
  if (deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) !=
      Z_OK) {
    return {};
  }
  std::string out(deflateBound(&z, static_cast<uLong>(data.size())), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return rc == Z_STREAM_END ? out : std::string();
}

bool ValidName(std::string_view name) {
  if (name.empty() || name.size() > 0xffff || name.front() == '/') return false;
  size_t start = 0;
  while (start <= name.size()) {
    const size_t slash = std::min(name.find('/', start), name.size());
    const std::string_view part = name.substr(start, slash - start);
    if (part.empty() || part == "." || part == "..") return false;
    start = slash + 1;
  }
  for (char c : name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == '\\') return false;
  }
  return true;
}

}  // namespace

ZipWriter::ZipWriter(uint16_t dos_time, uint16_t dos_date)
    : dos_time_(dos_time), dos_date_(dos_date) {}

Status ZipWriter::Add(std::string_view name, std::string_view data) {
  if (!ValidName(name))
    return InvalidArgumentError("zip entry name '" + std::string(name) +
                                "' is not a relative path");
  for (const Entry& e : entries_) {
    if (e.name == name)
      return InvalidArgumentError("zip entry '" + std::string(name) + "' added twice");
  }
  constexpr uint64_t kMax = std::numeric_limits<uint32_t>::max();
  if (data.size() >= kMax || out_.size() + data.size() + name.size() + 64 >= kMax) {
    return OutOfRangeError("zip archive would exceed 4 GiB at entry '" + std::string(name) + "'");
  }
  Entry e;
  e.name = std::string(name);
  e.size = static_cast<uint32_t>(data.size());
  e.crc = static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
  std::string deflated = Deflate(data);
  const bool stored = deflated.empty() || deflated.size() >= data.size();
  e.method = stored ? 0 : 8;
  const std::string_view payload = stored ? data : std::string_view(deflated);
  e.compressed_size = static_cast<uint32_t>(payload.size());
  e.offset = static_cast<uint32_t>(out_.size());

  Put32(&out_, 0x04034b50);  // Local file header.
  Put16(&out_, 20);          // Version needed: 2.0 (deflate).
  Put16(&out_, 1 << 11);     // Flags: names are UTF-8.
  Put16(&out_, e.method);
  Put16(&out_, dos_time_);
  Put16(&out_, dos_date_);
  Put32(&out_, e.crc);
  Put32(&out_, e.compressed_size);
  Put32(&out_, e.size);
  Put16(&out_, static_cast<uint16_t>(e.name.size()));
  Put16(&out_, 0);  // Extra field length.
  out_ += e.name;
  out_.append(payload.data(), payload.size());
  entries_.push_back(std::move(e));
  return Status::Ok();
}

std::string ZipWriter::Finish() {
  const uint32_t directory_offset = static_cast<uint32_t>(out_.size());
  for (const Entry& e : entries_) {
    Put32(&out_, 0x02014b50);     // Central directory header.
    Put16(&out_, (3 << 8) | 20);  // Made by: Unix, 2.0.
    Put16(&out_, 20);
    Put16(&out_, 1 << 11);
    Put16(&out_, e.method);
    Put16(&out_, dos_time_);
    Put16(&out_, dos_date_);
    Put32(&out_, e.crc);
    Put32(&out_, e.compressed_size);
    Put32(&out_, e.size);
    Put16(&out_, static_cast<uint16_t>(e.name.size()));
    Put16(&out_, 0);               // Extra.
    Put16(&out_, 0);               // Comment.
    Put16(&out_, 0);               // Disk number.
    Put16(&out_, 0);               // Internal attributes.
    Put32(&out_, 0100644u << 16);  // External attributes: a regular file, rw-r--r--.
    Put32(&out_, e.offset);
    out_ += e.name;
  }
  const uint32_t directory_size = static_cast<uint32_t>(out_.size()) - directory_offset;
  Put32(&out_, 0x06054b50);  // End of central directory.
  Put16(&out_, 0);
  Put16(&out_, 0);
  Put16(&out_, static_cast<uint16_t>(entries_.size()));
  Put16(&out_, static_cast<uint16_t>(entries_.size()));
  Put32(&out_, directory_size);
  Put32(&out_, directory_offset);
  Put16(&out_, 0);  // Comment length.
  entries_.clear();
  return std::move(out_);
}

void DosDateTime(int64_t unix_seconds, uint16_t* dos_time, uint16_t* dos_date) {
  const std::time_t t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  const int year = std::max(tm.tm_year + 1900, 1980);
  *dos_time = static_cast<uint16_t>((tm.tm_hour << 11) | (tm.tm_min << 5) | (tm.tm_sec / 2));
  *dos_date = static_cast<uint16_t>(((year - 1980) << 9) | ((tm.tm_mon + 1) << 5) | tm.tm_mday);
}

}  // namespace cartomatic::io
