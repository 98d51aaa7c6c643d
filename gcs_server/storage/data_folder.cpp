#include "gcs_server/storage/data_folder.h"

#include <sys/stat.h>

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

}  // namespace cartomatic::gcs
