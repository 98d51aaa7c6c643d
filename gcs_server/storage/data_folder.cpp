#include "gcs_server/storage/data_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

namespace cartomatic::gcs {
namespace {

namespace fs = std::filesystem;

// Narrows `path` to `mode` when group or others have any access; true if changed.
Result<bool> Narrow(const fs::path& path, const fs::path& root, mode_t mode) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    return UnavailableError("data folder: cannot stat " + fs::relative(path, root).string() + ": " +
                            std::strerror(errno));
  }
  if ((st.st_mode & 077) == 0) return false;
  if (::chmod(path.c_str(), mode) != 0) {
    return UnavailableError("data folder: cannot chmod " + fs::relative(path, root).string() +
                            ": " + std::strerror(errno));
  }
  return true;
}

}  // namespace

Result<DataFolderReport> SecureDataFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return UnavailableError("cannot create the data folder: " + ec.message());
  DataFolderReport report;
  Result<bool> top = Narrow(dir, dir, 0700);
  if (!top.ok()) return top.status();
  report.folders_fixed += *top ? 1 : 0;
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec);
  if (ec) return UnavailableError("cannot list the data folder: " + ec.message());
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) return UnavailableError("cannot list the data folder: " + ec.message());
    const fs::file_status st = it->symlink_status(ec);
    if (ec) continue;  // Gone meanwhile.
    if (fs::is_directory(st)) {
      Result<bool> fixed = Narrow(it->path(), dir, 0700);
      if (!fixed.ok()) return fixed.status();
      report.folders_fixed += *fixed ? 1 : 0;
    } else if (fs::is_regular_file(st)) {
      if (it.depth() == 0 && it->path().filename() == "token") continue;
      Result<bool> fixed = Narrow(it->path(), dir, 0600);
      if (!fixed.ok()) return fixed.status();
      report.files_fixed += *fixed ? 1 : 0;
    }
  }
  return report;
}

DataFolderLock::DataFolderLock(DataFolderLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

DataFolderLock& DataFolderLock::operator=(DataFolderLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

DataFolderLock::~DataFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // Releases the flock.
}

Result<DataFolderLock> LockDataFolder(const fs::path& dir) {
  const fs::path path = dir / "gcs.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) {
    return UnavailableError("data folder " + dir.string() +
                            ": cannot open gcs.lock: " + std::strerror(errno));
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char pid[32] = {};
    const ssize_t n = ::pread(fd, pid, sizeof(pid) - 1, 0);
    ::close(fd);
    std::string holder = n > 0 ? std::string(pid, static_cast<size_t>(n)) : std::string();
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    if (error == EWOULDBLOCK) {
      return FailedPreconditionError(
          "data folder " + dir.string() + " is in use by another gcs-server" +
          (holder.empty() ? std::string() : " (pid " + holder + ")") +
          ": one station per data folder (stop it, or give this one its own --data-dir)");
    }
    return UnavailableError("data folder " + dir.string() +
                            ": cannot lock gcs.lock: " + std::strerror(error));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    // The lock holds all the same; only the holder's pid in a refusal is lost.
  }
  return DataFolderLock(fd);
}

}  // namespace cartomatic::gcs
