// An in-memory ZIP archive writer (PKWARE APPNOTE 6.3, deflate or stored,
// no ZIP64): the ground station's one-archive mission download.
#ifndef CARTOMATIC_SHARED_IO_ZIP_ARCHIVE_H_
#define CARTOMATIC_SHARED_IO_ZIP_ARCHIVE_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::io {

// Not thread-safe. Entries keep the order they are added in.
class ZipWriter {
 public:
  // `dos_time`/`dos_date`: MS-DOS timestamp of every entry (default 1980-01-01 00:00).
  explicit ZipWriter(uint16_t dos_time = 0, uint16_t dos_date = (0 << 9) | (1 << 5) | 1);

  // Adds a file. Names must be relative, '/'-separated, without "..", and unique.
  // Errors: kInvalidArgument (bad or duplicate name), kOutOfRange (archive over 4 GiB).
  Status Add(std::string_view name, std::string_view data);

  // The archive (central directory appended). The writer is empty afterwards.
  std::string Finish();

 private:
  struct Entry {
    std::string name;
    uint32_t crc = 0;
    uint32_t compressed_size = 0;
    uint32_t size = 0;
    uint16_t method = 0;
    uint32_t offset = 0;
  };
  uint16_t dos_time_;
  uint16_t dos_date_;
  std::string out_;
  std::vector<Entry> entries_;
};

// MS-DOS date and time fields of a Unix time (UTC).
void DosDateTime(int64_t unix_seconds, uint16_t* dos_time, uint16_t* dos_date);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_ZIP_ARCHIVE_H_
