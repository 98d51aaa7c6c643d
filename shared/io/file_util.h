// Whole-file reads and crash-safe writes shared by the format adapters.
//
// Every file the project reads goes through OpenRegularFile (directly, or via
// ReadFileToString / the log readers): only regular files are accepted, so a
// FIFO, a device (/dev/zero) or a folder is refused at the door with an error
// naming the path instead of hanging or filling the memory; and each kind of
// file has a size cap (docs/operations.md "Input limits").
#ifndef CARTOMATIC_SHARED_IO_FILE_UTIL_H_
#define CARTOMATIC_SHARED_IO_FILE_UTIL_H_

#include <cstddef>
#include <string>
#include <string_view>

#include "shared/core/status.h"

namespace cartomatic::io {

// Size caps per kind of input. Larger files are refused with kOutOfRange.
inline constexpr size_t kMaxConfigFileBytes = size_t{16} << 20;  // JSON/YAML config, scenarios.
inline constexpr size_t kMaxDataFileBytes = size_t{256} << 20;   // Logs, trajectories, graphs.
inline constexpr size_t kMaxImageFileBytes = size_t{256} << 20;  // Map images.

// An open read-only file descriptor, closed on destruction. Move-only.
class ReadOnlyFile {
 public:
  ReadOnlyFile() = default;
  explicit ReadOnlyFile(int fd) : fd_(fd) {}
  ~ReadOnlyFile();
  ReadOnlyFile(ReadOnlyFile&& other) noexcept : fd_(other.Release()) {}
  ReadOnlyFile& operator=(ReadOnlyFile&& other) noexcept;
  ReadOnlyFile(const ReadOnlyFile&) = delete;
  ReadOnlyFile& operator=(const ReadOnlyFile&) = delete;

  int fd() const { return fd_; }
  // Hands the descriptor over (e.g. to gzdopen); the caller closes it.
  int Release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_ = -1;
};

// Opens `path` for reading if it is a regular file of at most `max_bytes`
// (as reported by the file system; /proc files report 0 and are capped while
// reading). Never blocks on a FIFO. kNotFound if missing; kInvalidArgument for
// a folder, FIFO, socket or device ("<path>: is a FIFO, not a regular file");
// kOutOfRange if larger than max_bytes; kUnavailable if it cannot be opened.
Result<ReadOnlyFile> OpenRegularFile(const std::string& path, size_t max_bytes);

// The bytes of a regular file of at most `max_bytes`, read in chunks so that a
// file that grows (or lies about its size) is still capped. Errors as
// OpenRegularFile, kOutOfRange when the cap is passed while reading,
// kUnavailable on a read error.
Result<std::string> ReadFileToString(const std::string& path,
                                     size_t max_bytes = kMaxConfigFileBytes);

// Writes `contents` to `path` through a temporary file in the same folder and a
// rename, so a reader (or a crash) never sees half a file. The file is created
// with `mode` (before the umask). kNotFound if the folder does not exist,
// kUnavailable if writing fails.
Status WriteFileAtomically(const std::string& path, std::string_view contents, int mode = 0644);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_FILE_UTIL_H_
