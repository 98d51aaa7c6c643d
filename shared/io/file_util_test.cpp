#include "shared/io/file_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "shared/io/io_test_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::io::testing::ReadAll;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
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
  EXPECT_THAT(ReadFileToString(dir), StatusIs(StatusCode::kUnavailable, HasSubstr("folder")));
  EXPECT_THAT((WriteFileAtomically(dir + "/no/such/file", "x")),
              StatusIs(StatusCode::kNotFound, HasSubstr("does not exist")));
}

}  // namespace
}  // namespace cartomatic::io
