#include "shared/io/zip_archive.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace cartomatic::io {
namespace {

// Runs a shell command and returns its stdout (the archive is checked by
// Info-ZIP's unzip, an implementation that is not ours).
std::string RunShell(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  pclose(pipe);
  return out;
}

class ZipArchiveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("zip_archive_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Save(const std::string& bytes) {
    const std::string path = (dir_ / "a.zip").string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(ZipArchiveTest, UnzipReadsBackEveryEntryExactly) {
  if (RunShell("command -v unzip").empty()) GTEST_SKIP() << "unzip is not installed";
  std::string text(20000, 'a');   // Compresses: stored as deflate.
  std::string noise(5000, '\0');  // Does not compress: stored as is.
  std::mt19937 rng(7);
  for (char& c : noise) c = static_cast<char>(rng());
  ZipWriter zip;
  ASSERT_TRUE(zip.Add("map.yaml", "image: map.pgm\n").ok());
  ASSERT_TRUE(zip.Add("maps/text.txt", text).ok());
  ASSERT_TRUE(zip.Add("noise.bin", noise).ok());
  ASSERT_TRUE(zip.Add("empty", "").ok());
  const std::string archive = zip.Finish();
  EXPECT_LT(archive.size(), text.size());  // The repeated text was deflated.
  const std::string path = Save(archive);
  EXPECT_NE(RunShell("unzip -t " + path).find("No errors detected"), std::string::npos);
  EXPECT_EQ(RunShell("unzip -p " + path + " map.yaml"), "image: map.pgm\n");
  EXPECT_EQ(RunShell("unzip -p " + path + " maps/text.txt"), text);
  EXPECT_EQ(RunShell("unzip -p " + path + " noise.bin"), noise);
  EXPECT_EQ(RunShell("unzip -p " + path + " empty"), "");
}

TEST(ZipWriterTest, RefusesUnsafeAndDuplicateNames) {
  ZipWriter zip;
  EXPECT_EQ(zip.Add("../etc/passwd", "x").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(zip.Add("/abs", "x").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(zip.Add("a//b", "x").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(zip.Add("a\\b", "x").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(zip.Add("", "x").code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(zip.Add("a", "x").ok());
  EXPECT_EQ(zip.Add("a", "y").code(), StatusCode::kInvalidArgument);
}

TEST(ZipWriterTest, DosDateTimeOfAKnownInstant) {
  uint16_t time = 0, date = 0;
  DosDateTime(1797163200, &time, &date);  // 2026-12-13 12:00:00 UTC.
  EXPECT_EQ(date, ((2026 - 1980) << 9) | (12 << 5) | 13);
  EXPECT_EQ(time, 12 << 11);
}

}  // namespace
}  // namespace cartomatic::io
