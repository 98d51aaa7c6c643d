#include "shared/io/file_util.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cartomatic::io {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

}  // namespace

Result<std::string> ReadFileToString(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return NotFoundError(path + ": no such file");
  if (std::filesystem::is_directory(status)) {
    return UnavailableError(path + ": is a folder, not a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return UnavailableError(path + ": cannot open: " + ErrnoText());
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return UnavailableError(path + ": read error: " + ErrnoText());
  return std::move(buffer).str();
}

Status WriteFileAtomically(const std::string& path, std::string_view contents) {
  const std::filesystem::path target(path);
  const std::filesystem::path folder =
      target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    return NotFoundError(path + ": folder " + folder.string() + " does not exist");
  }
  // The pid keeps two processes writing the same file from sharing a temporary.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return UnavailableError(tmp + ": cannot create: " + ErrnoText());
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      const std::string error = ErrnoText();
      std::filesystem::remove(tmp, ec);
      return UnavailableError(tmp + ": write error: " + error);
    }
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
