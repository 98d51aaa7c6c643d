#include "shared/testing/test_data.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace cartomatic::testing {

std::optional<std::string> DataFile(const std::string& relative) {
  const char* root = std::getenv("CARTOMATIC_DATA");
  const std::filesystem::path base = root && *root ? root : "../shared/data";
  const std::filesystem::path p = base / relative;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) return std::nullopt;
  return std::filesystem::absolute(p, ec).string();
}

namespace {

std::filesystem::path ProcessTempRoot() {
  return std::filesystem::temp_directory_path() / ("cartomatic_" + std::to_string(::getpid()));
}

// At exit, the process's folders go unless a test failed (they are the
// evidence) or CARTOMATIC_KEEP_TMP is set.
void RemoveTempRootIfPassed() {
  if (std::getenv("CARTOMATIC_KEEP_TMP") != nullptr) return;
  if (!::testing::UnitTest::GetInstance()->Passed()) return;
  std::error_code ec;
  std::filesystem::remove_all(ProcessTempRoot(), ec);
}

}  // namespace

std::string TempDir() {
  static const bool registered = std::atexit(RemoveTempRootIfPassed) == 0;
  (void)registered;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  const std::filesystem::path p = ProcessTempRoot() / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace cartomatic::testing
