// The station's data folder (missions.db and its WAL, the operator token,
// exports) is private to the user running it (issue 18: missions.db was
// world-readable): folders 0700, files 0600. gcs-server runs with umask 077
// for what it creates; this fixes what existed before, at start, before the
// store opens.
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_DATA_FOLDER_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_DATA_FOLDER_H_

#include <filesystem>

#include "shared/core/status.h"

namespace cartomatic::gcs {

struct DataFolderReport {
  int folders_fixed = 0;  // Modes narrowed to 0700.
  int files_fixed = 0;    // Modes narrowed to 0600.
};

// Creates `dir` if needed, then narrows the mode of it and of every folder and
// regular file under it (symlinks are neither followed nor changed). The
// `token` file at the top is left as it is: LoadOrCreateToken refuses a
// widened one on purpose (someone may have read it; the operator decides).
// kUnavailable naming the entry (relative to `dir`) when a mode cannot be set.
Result<DataFolderReport> SecureDataFolder(const std::filesystem::path& dir);

// One station per data folder (harden5, issue 18 §3 "two stations on one data
// folder"): both would resume the same running mission from missions.db and
// write its rows twice. An exclusive flock(2) on DIR/gcs.lock, held for the
// lock's lifetime; the kernel drops it when the process dies, so a station
// restarted after a crash (the runner's supervision) takes it again at once.
class DataFolderLock {
 public:
  DataFolderLock(DataFolderLock&& other) noexcept;
  DataFolderLock& operator=(DataFolderLock&& other) noexcept;
  DataFolderLock(const DataFolderLock&) = delete;
  DataFolderLock& operator=(const DataFolderLock&) = delete;
  ~DataFolderLock();

 private:
  friend Result<DataFolderLock> LockDataFolder(const std::filesystem::path& dir);
  explicit DataFolderLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

// kFailedPrecondition "data folder DIR is in use by another gcs-server (pid
// N)" when another holder has it; kUnavailable when the lock file cannot be
// opened. Writes this process's pid into the file for that message.
Result<DataFolderLock> LockDataFolder(const std::filesystem::path& dir);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_DATA_FOLDER_H_
