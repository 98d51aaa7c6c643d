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

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_DATA_FOLDER_H_
