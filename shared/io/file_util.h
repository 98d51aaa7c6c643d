// Whole-file reads and crash-safe writes shared by the format adapters.
#ifndef CARTOMATIC_SHARED_IO_FILE_UTIL_H_
#define CARTOMATIC_SHARED_IO_FILE_UTIL_H_

#include <string>
#include <string_view>

#include "shared/core/status.h"

namespace cartomatic::io {

// The bytes of a file. kNotFound if it does not exist, kUnavailable if it
// exists but cannot be read (a folder, no permission, I/O error).
Result<std::string> ReadFileToString(const std::string& path);

// Writes `contents` to `path` through a temporary file in the same folder and a
// rename, so a reader (or a crash) never sees half a file. kNotFound if the
// folder does not exist, kUnavailable if writing fails.
Status WriteFileAtomically(const std::string& path, std::string_view contents);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_FILE_UTIL_H_
