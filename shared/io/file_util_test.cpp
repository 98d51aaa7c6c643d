#include "shared/io/file_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "shared/io/io_test_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::io::testing::ReadAll;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(FileUtilTest, WriteThenRead) {
  const std::string path = ::cartomatic::testing::TempDir() + "/a.bin";
  const std::string bytes("binary\0data\n", 12);
  ASSERT_THAT((WriteFileAtomically(path, bytes)), IsOk());
  const Result<std::string> read = ReadFileToString(path);
  ASSERT_THAT(read, IsOk());
  EXPECT_EQ(*read, bytes);
  // Overwriting replaces the contents and leaves no temporary behind.
  ASSERT_THAT((WriteFileAtomically(path, "short")), IsOk());
  EXPECT_EQ(ReadAll(path), "short");
  EXPECT_EQ(
      std::distance(std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()),
                    std::filesystem::directory_iterator()),
      1);
}

TEST(FileUtilTest, Errors) {
  const std::string dir = ::cartomatic::testing::TempDir();
  EXPECT_THAT(ReadFileToString(dir + "/missing"),
              StatusIs(StatusCode::kNotFound, HasSubstr("missing")));
  EXPECT_THAT(ReadFileToString(dir),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr(dir), HasSubstr("folder, not a regular file"))));
  EXPECT_THAT((WriteFileAtomically(dir + "/no/such/file", "x")),
              StatusIs(StatusCode::kNotFound, HasSubstr("does not exist")));
}

// Issue 18: `map-info /dev/zero` allocated 4.2 GB, a FIFO as --map hung.
TEST(FileUtilTest, RefusesDevicesAndFifosWithoutBlocking) {
  EXPECT_THAT(ReadFileToString("/dev/zero"),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("/dev/zero"), HasSubstr("character device"))));
  const std::string fifo = ::cartomatic::testing::TempDir() + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No writer ever opens it: a blocking open would hang the test.
  EXPECT_THAT(ReadFileToString(fifo),
              StatusIs(StatusCode::kInvalidArgument, AllOf(HasSubstr(fifo), HasSubstr("FIFO"))));
  EXPECT_THAT(OpenRegularFile(fifo, 100), StatusIs(StatusCode::kInvalidArgument, ::testing::_));
}

// harden5 (issue 18 §3): a symlink loop was "UNAVAILABLE: cannot stat"
// (exit 1, a system failure); it is a bad path (exit 2). A folder and an
// empty file are refused or read as what they are.
TEST(FileUtilTest, SymlinkLoopFolderAndEmptyFile) {
  const std::string dir = ::cartomatic::testing::TempDir();
  const std::string loop = dir + "/loop";
  ::unlink(loop.c_str());
  ASSERT_EQ(::symlink("loop", loop.c_str()), 0);
  EXPECT_THAT(ReadFileToString(loop),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr(loop), HasSubstr("not a usable path"))));
  EXPECT_THAT(ReadFileToString(dir), StatusIs(StatusCode::kInvalidArgument, HasSubstr("folder")));
  const std::string empty = dir + "/empty";
  ASSERT_THAT(WriteFileAtomically(empty, ""), IsOk());
  EXPECT_THAT(ReadFileToString(empty), IsOk());
  EXPECT_TRUE(ReadFileToString(empty)->empty());
}

TEST(FileUtilTest, SizeCapApplies) {
  const std::string path = ::cartomatic::testing::TempDir() + "/big";
  ASSERT_THAT((WriteFileAtomically(path, std::string(1000, 'x'))), IsOk());
  EXPECT_THAT(ReadFileToString(path, 999),
              StatusIs(StatusCode::kOutOfRange, AllOf(HasSubstr(path), HasSubstr("999"))));
  EXPECT_THAT(ReadFileToString(path, 1000), IsOk());
  // /proc files report size 0; the cap holds while reading.
  const Result<std::string> stat = ReadFileToString("/proc/self/stat", 1 << 20);
  ASSERT_THAT(stat, IsOk());
  EXPECT_FALSE(stat->empty());
  EXPECT_THAT(ReadFileToString("/proc/self/stat", 4),
              StatusIs(StatusCode::kOutOfRange, ::testing::_));
}

TEST(FileUtilTest, WriteAtomicallyAppliesTheMode) {
  const std::string path = ::cartomatic::testing::TempDir() + "/secret";
  ASSERT_THAT((WriteFileAtomically(path, "token", 0600)), IsOk());
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

}  // namespace
}  // namespace cartomatic::io
