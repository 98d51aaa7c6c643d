#include "shared/io/carmen_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::testing::IsNearly;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;

Result<CarmenLog> Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseCarmenLog(in, "test.clf");
}

// A FLASER line with n beams of `range` each.
std::string Flaser(int n, const std::string& range = "1.5",
                   const std::string& tail = "1 2 0.5 3 4 0.25 100.5 host 0.1") {
  std::string s = "FLASER " + std::to_string(n);
  for (int k = 0; k < n; ++k) s += " " + range;
  return s + " " + tail;
}

TEST(ParseCarmenLogTest, ReadsFlaserOdomAndSkipsTheRest) {
  const Result<CarmenLog> log = Parse(
      "# message formats defined: PARAM SYNC ODOM FLASER\n"
      "PARAM robot_frontlaser_offset 0.0 nohost 0\n"
      "\n"
      "ODOM 0.5 -1 3.0 0.2 -0.1 0 99.25 host 99.3\n"
      "FLASER 3 1.0 2.5 81.91 1 2 0.5 3 4 0.25 100.5 host 0.1\r\n"
      "SYNC whatever\n"
      "NEFF 1 2 3\n"
      "TRUEPOS 1 2 3\n"
      "BRANDNEW 1 2\n");
  ASSERT_THAT(log, IsOk());
  EXPECT_EQ(log->skipped_lines, 7u);
  ASSERT_EQ(log->odometry.size(), 1u);
  EXPECT_DOUBLE_EQ(log->odometry[0].timestamp, 99.25);
  EXPECT_THAT(log->odometry[0].pose, IsNearly(Pose2(0.5, -1, 3.0), 1e-12));
  EXPECT_DOUBLE_EQ(log->odometry[0].tv, 0.2);
  EXPECT_DOUBLE_EQ(log->odometry[0].rv, -0.1);

  ASSERT_EQ(log->scans.size(), 1u);
  const LogScan& scan = log->scans[0];
  EXPECT_DOUBLE_EQ(scan.timestamp, 100.5);
  EXPECT_THAT(scan.laser.ranges, ElementsAre(1.0f, 2.5f, 81.91f));
  EXPECT_DOUBLE_EQ(scan.laser.angle_min, -kPi / 2);
  EXPECT_DOUBLE_EQ(scan.laser.angle_increment, kPi / 2);  // 3 beams over 180 degrees.
  EXPECT_THAT(scan.pose, IsNearly(Pose2(1, 2, 0.5), 1e-12));
  EXPECT_TRUE(scan.has_odometry);
  EXPECT_THAT(scan.odometry, IsNearly(Pose2(3, 4, 0.25), 1e-12));
  EXPECT_FALSE(!scan.laser.IsReturn(1));
  EXPECT_TRUE(!scan.laser.IsReturn(2));
}

TEST(ParseCarmenLogTest, FlaserAngularStepsFollowCarmen) {
  for (const auto& [n, step_deg] :
       std::vector<std::pair<int, double>>{{181, 1.0}, {361, 0.5}, {180, 1.0}, {360, 0.5}}) {
    const Result<CarmenLog> log = Parse(Flaser(n) + "\n");
    ASSERT_THAT(log, IsOk());
    const LogScan& scan = log->scans.at(0);
    EXPECT_NEAR(scan.laser.angle_increment, DegToRad(step_deg), 1e-12) << n;
    EXPECT_NEAR(scan.laser.BeamAngle(0), -kPi / 2, 1e-12) << n;
  }
}

TEST(ParseCarmenLogTest, ReadsRobotLaser) {
  // type start fov res max accuracy remission_mode n r.. m rem.. laser(3) robot(3)
  // tv rv fsd ssd turn_axis ipc host logger.
  const Result<CarmenLog> log = Parse(
      "ROBOTLASER1 0 -1.5 3.0 0.75 30 0.01 0 5 1 2 3 4 5 2 9 9 "
      "1.1 2.2 0.3 1.0 2.0 0.25 0.1 0.0 0.5 0.3 1e6 42.5 host 42.6\n");
  ASSERT_THAT(log, IsOk());
  ASSERT_EQ(log->scans.size(), 1u);
  const LogScan& scan = log->scans[0];
  EXPECT_EQ(scan.laser.ranges.size(), 5u);
  EXPECT_DOUBLE_EQ(scan.laser.angle_min, -1.5);
  EXPECT_DOUBLE_EQ(scan.laser.angle_increment, 0.75);
  EXPECT_DOUBLE_EQ(scan.laser.range_max, 30.0);
  EXPECT_THAT(scan.pose, IsNearly(Pose2(1.1, 2.2, 0.3), 1e-12));
  EXPECT_THAT(scan.odometry, IsNearly(Pose2(1.0, 2.0, 0.25), 1e-12));
  EXPECT_DOUBLE_EQ(scan.timestamp, 42.5);
  EXPECT_TRUE(scan.laser.intensities.empty()) << "2 remissions for 5 readings: dropped";
}

TEST(ParseCarmenLogTest, KeepsRobotLaserRemissionsOnePerReading) {
  const Result<CarmenLog> log = Parse(
      "ROBOTLASER1 0 -1.5 3.0 0.75 30 0.01 1 3 1 2 3 3 0.5 120 0 "
      "1.1 2.2 0.3 1.0 2.0 0.25 0.1 0.0 0.5 0.3 1e6 42.5 host 42.6\n");
  ASSERT_THAT(log, IsOk());
  ASSERT_EQ(log->scans.size(), 1u);
  EXPECT_THAT(log->scans[0].laser.intensities, ::testing::ElementsAre(0.5f, 120.0f, 0.0f));
  EXPECT_THAT(Parse("ROBOTLASER1 0 -1.5 3.0 0.75 30 0.01 1 3 1 2 3 3 0.5 -1 0 "
                    "1.1 2.2 0.3 1.0 2.0 0.25 0.1 0.0 0.5 0.3 1e6 42.5 host 42.6\n"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("remission 2 is negative")));
}

// ---------------------------------------------------------------------------
// Errors name the file, the line and the field.

TEST(ParseCarmenLogTest, TruncatedLine) {
  std::string line = Flaser(10);
  line.resize(line.size() - 20);
  EXPECT_THAT(Parse("# header\n" + line + "\n"),
              StatusIs(StatusCode::kDataLoss,
                       AllOf(HasSubstr("test.clf:2"), HasSubstr("FLASER"), HasSubstr("truncated"),
                             HasSubstr("num_readings = 10"))));
}

TEST(ParseCarmenLogTest, BeamCountThatDoesNotMatch) {
  std::string line = Flaser(10);
  line.replace(0, 9, "FLASER 9 ");
  EXPECT_THAT(
      Parse(line + "\n"),
      StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("test.clf:1"), HasSubstr("does not match"))));
}

TEST(ParseCarmenLogTest, AbsurdBeamCounts) {
  for (const char* n : {"0", "-3", "20000"}) {
    EXPECT_THAT(Parse(std::string("FLASER ") + n + " 1 2 3\n"),
                StatusIs(StatusCode::kOutOfRange,
                         AllOf(HasSubstr("test.clf:1"), HasSubstr("'num_readings'"))))
        << n;
  }
  EXPECT_THAT(Parse("FLASER many 1 2 3\n"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("'num_readings': not an integer")));
}

TEST(ParseCarmenLogTest, NonNumericRangeNamesTheBeam) {
  std::string line = "FLASER 20";
  for (int k = 1; k <= 20; ++k) line += k == 17 ? " 1.2x" : " 1.0";
  line += " 1 2 0.5 3 4 0.25 100.5 host 0.1";
  EXPECT_THAT(Parse(Flaser(3) + "\n" + line + "\n"),
              StatusIs(StatusCode::kDataLoss,
                       AllOf(HasSubstr("test.clf:2"), HasSubstr("'range 17'"), HasSubstr("1.2x"))));
}

TEST(ParseCarmenLogTest, NonFiniteAndNegativeRanges) {
  EXPECT_THAT(Parse(Flaser(3, "nan") + "\n"),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("'range 1'"), HasSubstr("finite"))));
  EXPECT_THAT(Parse(Flaser(3, "inf") + "\n"), StatusIs(StatusCode::kDataLoss, HasSubstr("finite")));
  EXPECT_THAT(
      Parse(Flaser(3, "-0.5") + "\n"),
      StatusIs(StatusCode::kOutOfRange, AllOf(HasSubstr("'range 1'"), HasSubstr("negative"))));
}

TEST(ParseCarmenLogTest, NonNumericPoseAndTimestampFields) {
  EXPECT_THAT(
      Parse(Flaser(3, "1", "1 2 0.5 3 4 0.25 soon host 0.1") + "\n"),
      StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("'ipc_timestamp'"), HasSubstr("soon"))));
  EXPECT_THAT(Parse(Flaser(3, "1", "1 2 0.5 3 y 0.25 100 host 0.1") + "\n"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("'odom_y'")));
  EXPECT_THAT(Parse("ODOM 0 0 0 0 0 0 1.0 host\n"),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("ODOM"), HasSubstr("truncated"))));
  EXPECT_THAT(Parse("ODOM 0 0 0 fast 0 0 1.0 host 1.0\n"),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("ODOM"), HasSubstr("'tv'"))));
}

// Issue 18: a timestamp of 1e300 reached TimeFromSeconds (float-to-integer
// overflow, UB); extreme but finite values are refused here, naming the field.
TEST(ParseCarmenLogTest, ImplausibleValuesAreRefused) {
  EXPECT_THAT(
      Parse(Flaser(181, "1.5", "1 2 0.5 3 4 0.25 1e300 host 0.1") + "\n"),
      StatusIs(StatusCode::kOutOfRange,
               AllOf(HasSubstr("test.clf:1"), HasSubstr("'ipc_timestamp'"), HasSubstr("1e300"))));
  EXPECT_THAT(Parse(Flaser(181, "1.5", "1e15 2 0.5 3 4 0.25 1 host 0.1") + "\n"),
              StatusIs(StatusCode::kOutOfRange, AllOf(HasSubstr("'x'"), HasSubstr("1e15"))));
  EXPECT_THAT(Parse(Flaser(181, "1e300") + "\n"),
              StatusIs(StatusCode::kOutOfRange,
                       AllOf(HasSubstr("'range 1'"), HasSubstr("implausible range"))));
  EXPECT_THAT(Parse("ODOM 0 0 0 0 0 0 -1e200 host 1.0\n"),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("'ipc_timestamp'")));
  // The no-return code (81.91) and real timestamps still parse.
  EXPECT_THAT(Parse(Flaser(181, "81.91", "1 2 0.5 3 4 0.25 1230000000.5 host 0.1") + "\n"), IsOk());
}

TEST(ParseCarmenLogTest, LineLengthIsCapped) {
  CarmenOptions options;
  options.max_line_bytes = 100;
  std::istringstream in("# short\n" + std::string(5000, 'x') + "\n");
  EXPECT_THAT(ParseCarmenLog(in, "test.clf", options),
              StatusIs(StatusCode::kOutOfRange,
                       AllOf(HasSubstr("test.clf:2"), HasSubstr("longer than 100 bytes"))));
}

// ---------------------------------------------------------------------------
// Files.

TEST(ReadCarmenLogTest, RefusesDevices) {
  EXPECT_THAT(ReadCarmenLog("/dev/zero"),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("/dev/zero"), HasSubstr("not a regular file"))));
}

long PeakRssKb() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

// Issue 18: a 14 MB gzip holding one 3 GB line cost 2.1 GB and 13 s. The line
// cap stops it after 1 MiB in constant memory; here a 64 MiB line.
TEST(ReadCarmenLogTest, OneHugeLineInsideGzipFailsFast) {
  const std::string path = ::cartomatic::testing::TempDir() + "/huge.gz";
  {
    gzFile gz = gzopen(path.c_str(), "wb1");
    ASSERT_NE(gz, nullptr);
    const std::string chunk(1 << 20, '7');
    for (int k = 0; k < 64; ++k) {
      ASSERT_EQ(gzwrite(gz, chunk.data(), static_cast<unsigned>(chunk.size())),
                static_cast<int>(chunk.size()));
    }
    ASSERT_EQ(gzclose(gz), Z_OK);
  }
  const long rss_before = PeakRssKb();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(ReadCarmenLog(path),
              StatusIs(StatusCode::kOutOfRange,
                       AllOf(HasSubstr("huge.gz:1"), HasSubstr("longer than 1048576 bytes"))));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_LT(PeakRssKb() - rss_before, 16 * 1024);  // KiB: far below the 64 MiB line.
}

TEST(ReadCarmenLogTest, DecompressedSizeIsCapped) {
  const std::string path = ::cartomatic::testing::TempDir() + "/log.gz";
  std::string text;
  for (int k = 0; k < 100; ++k) text += "ODOM 0 0 0 0 0 0 1 h 1\n";
  gzFile gz = gzopen(path.c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())),
            static_cast<int>(text.size()));
  ASSERT_EQ(gzclose(gz), Z_OK);
  CarmenOptions options;
  options.max_file_bytes = text.size();
  EXPECT_THAT(ReadCarmenLog(path, options), IsOk());
  options.max_file_bytes = text.size() - 1;
  EXPECT_THAT(ReadCarmenLog(path, options),
              StatusIs(StatusCode::kOutOfRange, AllOf(HasSubstr("log.gz"), HasSubstr("limit"))));
}

TEST(ReadCarmenLogTest, MissingFileIsNotFound) {
  EXPECT_THAT(ReadCarmenLog(::cartomatic::testing::TempDir() + "/none.clf"),
              StatusIs(StatusCode::kNotFound, HasSubstr("none.clf")));
}

TEST(ReadCarmenLogTest, ReadsGzipAndReportsTruncatedGzip) {
  const std::string dir = ::cartomatic::testing::TempDir();
  std::string text;
  for (int k = 0; k < 200; ++k) text += Flaser(181, "2.25") + "\nODOM 0 0 0 0 0 0 1 h 1\n";
  gzFile gz = gzopen((dir + "/log.gz").c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())),
            static_cast<int>(text.size()));
  ASSERT_EQ(gzclose(gz), Z_OK);

  const Result<CarmenLog> log = ReadCarmenLog(dir + "/log.gz");
  ASSERT_THAT(log, IsOk());
  EXPECT_EQ(log->scans.size(), 200u);
  EXPECT_EQ(log->odometry.size(), 200u);

  std::ifstream in(dir + "/log.gz", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.gz", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THAT(ReadCarmenLog(dir + "/cut.gz"),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("cut.gz"), HasSubstr("gzip"))));
}

TEST(ReadCarmenLogTest, MitCsail) {
  CARTO_REQUIRE_DATA_FILE(path, "slam/mit-csail.clf");
  const auto start = std::chrono::steady_clock::now();
  const Result<CarmenLog> log = ReadCarmenLog(path);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ASSERT_THAT(log, IsOk());
  RecordProperty("parse_ms", std::to_string(ms));
  EXPECT_LT(ms, 1000.0);  // Gross regression guard; it takes a few tens of ms.

  ASSERT_EQ(log->scans.size(), 1988u);
  EXPECT_TRUE(log->odometry.empty());  // The raw MIT log has odometry inside FLASER only.
  const LogScan& first = log->scans.front();
  EXPECT_EQ(first.laser.ranges.size(), 361u);
  EXPECT_NEAR(first.laser.angle_increment, DegToRad(0.5), 1e-12);
  EXPECT_NEAR(first.laser.angle_min, -kPi / 2, 1e-12);
  EXPECT_FLOAT_EQ(first.laser.ranges[0], 1.40f);
  EXPECT_THAT(first.pose, IsNearly(Pose2(576.536523, 0.106594, -2.255213), 1e-9));
  EXPECT_DOUBLE_EQ(first.timestamp, 1134864629.895182);
  EXPECT_NEAR(log->scans.back().timestamp - first.timestamp, 424.0, 1.0);
  EXPECT_TRUE(
      std::is_sorted(log->scans.begin(), log->scans.end(),
                     [](const LogScan& a, const LogScan& b) { return a.timestamp < b.timestamp; }));
  EXPECT_TRUE(!first.laser.IsReturn(24));  // 81.91 in the file.
}

TEST(ReadCarmenLogTest, IntelCorrectedGzip) {
  CARTO_REQUIRE_DATA_FILE(path, "slam/intel-corrected.log.gz");
  const Result<CarmenLog> log = ReadCarmenLog(path);
  ASSERT_THAT(log, IsOk());
  ASSERT_EQ(log->scans.size(), 910u);
  EXPECT_EQ(log->scans[0].laser.ranges.size(), 180u);
  EXPECT_NEAR(log->scans[0].laser.angle_increment, DegToRad(1.0), 1e-12);
  EXPECT_FALSE(log->odometry.empty());
  EXPECT_GT(log->skipped_lines, 0u);  // NEFF, PARAM and comments.
}

}  // namespace
}  // namespace cartomatic::io
