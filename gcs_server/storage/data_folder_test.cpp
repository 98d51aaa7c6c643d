#include "gcs_server/storage/data_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::gcs {
namespace {

namespace fs = std::filesystem;

unsigned Mode(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return st.st_mode & 07777;
}

void Touch(const fs::path& p, unsigned mode) {
  std::ofstream(p) << "x";
  ASSERT_EQ(::chmod(p.c_str(), mode), 0);
}

// Issue 18: a data folder made before (or by another tool) with 0755/0644
// is narrowed at start; the token file is left for its own check.
TEST(DataFolderTest, ExistingFilesAndFoldersAreNarrowedAtOpen) {
  const fs::path dir = fs::path(cartomatic::testing::TempDir()) / "gcs";
  fs::create_directories(dir / "exports" / "m1");
  ASSERT_EQ(::chmod(dir.c_str(), 0755), 0);
  ASSERT_EQ(::chmod((dir / "exports").c_str(), 0775), 0);
  ASSERT_EQ(::chmod((dir / "exports" / "m1").c_str(), 0700), 0);
  Touch(dir / "missions.db", 0644);
  Touch(dir / "missions.db-wal", 0664);
  Touch(dir / "exports" / "m1" / "map.pgm", 0666);
  Touch(dir / "token", 0644);
  Touch(dir / "private", 0600);
  fs::create_symlink("/etc/hostname", dir / "link");

  Result<DataFolderReport> report = SecureDataFolder(dir);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(Mode(dir), 0700u);
  EXPECT_EQ(Mode(dir / "exports"), 0700u);
  EXPECT_EQ(Mode(dir / "exports" / "m1"), 0700u);
  EXPECT_EQ(Mode(dir / "missions.db"), 0600u);
  EXPECT_EQ(Mode(dir / "missions.db-wal"), 0600u);
  EXPECT_EQ(Mode(dir / "exports" / "m1" / "map.pgm"), 0600u);
  EXPECT_EQ(Mode(dir / "private"), 0600u);
  EXPECT_EQ(Mode(dir / "token"), 0644u) << "refused later by LoadOrCreateToken, not hidden";
  EXPECT_EQ(report->folders_fixed, 2);  // The top and exports.
  EXPECT_EQ(report->files_fixed, 3);
  // Twice is a no-op.
  report = SecureDataFolder(dir);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->folders_fixed + report->files_fixed, 0);
}

TEST(DataFolderTest, CreatesAMissingFolder) {
  const fs::path dir = fs::path(cartomatic::testing::TempDir()) / "new" / "gcs";
  ASSERT_TRUE(SecureDataFolder(dir).ok());
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_EQ(Mode(dir) & 077, 0u);
}

// harden5 (issue 18 §3): a second station on the same data folder is refused
// with a message naming the holder; the lock goes with its holder (a crashed
// station's restart takes it again).
TEST(DataFolderTest, OneStationPerDataFolder) {
  const fs::path dir = fs::path(cartomatic::testing::TempDir()) / "gcs_lock";
  fs::remove_all(dir);
  fs::create_directories(dir);
  Result<DataFolderLock> first = LockDataFolder(dir);
  ASSERT_THAT(first, cartomatic::testing::IsOk());
  EXPECT_EQ(Mode(dir / "gcs.lock") & 077, 0u);
  EXPECT_THAT(LockDataFolder(dir),
              cartomatic::testing::StatusIs(
                  StatusCode::kFailedPrecondition,
                  ::testing::AllOf(::testing::HasSubstr("in use by another gcs-server"),
                                   ::testing::HasSubstr("pid " + std::to_string(::getpid())))));
  { DataFolderLock moved = std::move(first).value(); }  // Released here.
  EXPECT_THAT(LockDataFolder(dir), cartomatic::testing::IsOk());
  EXPECT_THAT(LockDataFolder(dir / "missing"),
              cartomatic::testing::StatusIs(StatusCode::kUnavailable,
                                            ::testing::HasSubstr("cannot open gcs.lock")));
}

}  // namespace
}  // namespace cartomatic::gcs
