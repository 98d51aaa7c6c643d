#include "shared/io/file_util.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace cartomatic::io {
namespace {

std::string ErrnoText(int error) { return std::strerror(error); }

const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

std::string Bytes(size_t n) { return std::to_string(n) + " bytes"; }

}  // namespace

ReadOnlyFile::~ReadOnlyFile() {
  if (fd_ >= 0) ::close(fd_);
}

ReadOnlyFile& ReadOnlyFile::operator=(ReadOnlyFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.Release();
  }
  return *this;
}

Result<ReadOnlyFile> OpenRegularFile(const std::string& path, size_t max_bytes) {
  // stat first so that a device is never opened (opening one can have effects);
  // fstat below checks the file actually opened.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int error = errno;
    if (error == ENOENT || error == ENOTDIR) return NotFoundError(path + ": no such file");
    // A symlink loop or an over-long name is a bad path, not the system
    // failing (harden5: exit 2 like any bad input, docs/operations.md).
    if (error == ELOOP || error == ENAMETOOLONG) {
      return InvalidArgumentError(path + ": not a usable path: " + ErrnoText(error));
    }
    return UnavailableError(path + ": cannot stat: " + ErrnoText(error));
  }
  if (!S_ISREG(st.st_mode)) {
    return InvalidArgumentError(path + ": is " + KindOf(st.st_mode) + ", not a regular file");
  }
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT || error == ENOTDIR) return NotFoundError(path + ": no such file");
    return UnavailableError(path + ": cannot open: " + ErrnoText(error));
  }
  ReadOnlyFile file(fd);
  if (::fstat(fd, &st) != 0) return UnavailableError(path + ": cannot stat: " + ErrnoText(errno));
  if (!S_ISREG(st.st_mode)) {
    return InvalidArgumentError(path + ": is " + KindOf(st.st_mode) + ", not a regular file");
  }
  if (st.st_size > 0 && static_cast<uint64_t>(st.st_size) > max_bytes) {
    return OutOfRangeError(path + ": " + Bytes(static_cast<size_t>(st.st_size)) +
                           " exceeds the limit of " + Bytes(max_bytes) + " for this kind of file");
  }
  // Back to blocking reads (a no-op for regular files, but explicit).
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return file;
}

Result<std::string> ReadFileToString(const std::string& path, size_t max_bytes) {
  Result<ReadOnlyFile> file = OpenRegularFile(path, max_bytes);
  if (!file.ok()) return file.status();
  std::string out;
  std::array<char, 1 << 16> chunk;
  while (true) {
    const ssize_t n = ::read(file->fd(), chunk.data(), chunk.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return UnavailableError(path + ": read error: " + ErrnoText(errno));
    }
    if (n == 0) break;
    if (out.size() + static_cast<size_t>(n) > max_bytes) {
      return OutOfRangeError(path + ": more than " + Bytes(max_bytes) +
                             ", the limit for this kind of file");
    }
    out.append(chunk.data(), static_cast<size_t>(n));
  }
  return out;
}

Status WriteFileAtomically(const std::string& path, std::string_view contents, int mode) {
  const std::filesystem::path target(path);
  const std::filesystem::path folder =
      target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    return NotFoundError(path + ": folder " + folder.string() + " does not exist");
  }
  // The pid keeps two processes writing the same file from sharing a temporary.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd =
      ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, static_cast<mode_t>(mode));
  if (fd < 0) return UnavailableError(tmp + ": cannot create: " + ErrnoText(errno));
  size_t written = 0;
  int error = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = errno;
      break;
    }
    written += static_cast<size_t>(n);
  }
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    std::filesystem::remove(tmp, ec);
    return UnavailableError(tmp + ": write error: " + ErrnoText(error));
  }
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return UnavailableError(path +
                            ": cannot rename the temporary file into place: " + ec.message());
  }
  return Status::Ok();
}

}  // namespace cartomatic::io
