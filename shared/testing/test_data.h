// The reference data folder (../shared/data) for tests: one setting,
// CARTOMATIC_DATA, set by CTest from the CMake cache. Tests that need a file
// call RequireDataFile(), which skips the test with a clear message when the
// data is not there.
#ifndef CARTOMATIC_SHARED_TESTING_TEST_DATA_H_
#define CARTOMATIC_SHARED_TESTING_TEST_DATA_H_

#include <gtest/gtest.h>

#include <optional>
#include <string>

namespace cartomatic::testing {

// Absolute path of `relative` under the data folder, or nullopt if missing.
std::optional<std::string> DataFile(const std::string& relative);

// A fresh empty temporary directory for the running test, under
// $TMPDIR/cartomatic_<pid>/, removed at exit when every test passed (kept on a
// failure, or with CARTOMATIC_KEEP_TMP set).
std::string TempDir();

}  // namespace cartomatic::testing

#define CARTO_REQUIRE_DATA_FILE(var, relative)                                         \
  std::string var;                                                                     \
  do {                                                                                 \
    auto _p = ::cartomatic::testing::DataFile(relative);                               \
    if (!_p)                                                                           \
      GTEST_SKIP() << "reference data " << relative                                    \
                   << " not found (set CARTOMATIC_DATA to the ../shared/data folder)"; \
    var = *_p;                                                                         \
  } while (0)

#endif  // CARTOMATIC_SHARED_TESTING_TEST_DATA_H_
