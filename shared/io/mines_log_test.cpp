#include "shared/io/mines_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::testing::IsNearly;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
constexpr double kWheelTurn = 2.0 * kPi * 0.077;  // Metres per 2000 ticks.

// A 707-column line like exp2.dat's: all ranges `range_mm` unless overridden.
std::string Line(int64_t micros, int64_t left, int64_t right, int range_mm = 1000,
                 int special_beam = -1, const std::string& special = "") {
  std::string s =
      std::to_string(micros) + " 14554 " + std::to_string(left) + " " + std::to_string(right);
  for (int c = 5; c <= 24; ++c) s += " 0";
  for (int k = 0; k < 682; ++k) {
    s += " " + (k == special_beam ? special : std::to_string(range_mm));
  }
  return s + " 0\n";
}

Result<MinesLog> Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseMinesLog(in, "exp.dat");
}

TEST(ParseMinesLogTest, ReadsTimestampsRangesAndBeamGeometry) {
  const Result<MinesLog> log =
      Parse(Line(1'000'000, 0, 0, 1234, 5, "0") + Line(1'100'000, 0, 0, 5580));
  ASSERT_THAT(log, IsOk());
  ASSERT_EQ(log->scans.size(), 2u);
  const LogScan& scan = log->scans[0];
  EXPECT_DOUBLE_EQ(scan.timestamp, 1.0);
  EXPECT_DOUBLE_EQ(log->scans[1].timestamp, 1.1);
  ASSERT_EQ(scan.laser.ranges.size(), 682u);
  EXPECT_FLOAT_EQ(scan.laser.ranges[0], 1.234f);
  EXPECT_TRUE(!scan.laser.IsReturn(5));  // 0 mm.
  EXPECT_FALSE(!scan.laser.IsReturn(6));
  EXPECT_FALSE(!log->scans[1].laser.IsReturn(0));  // 5.58 m is a return.
  EXPECT_NEAR(scan.laser.BeamAngle(0), DegToRad(-120.0), 1e-12);
  EXPECT_NEAR(scan.laser.BeamAngle(681), DegToRad(120.0), 1e-12);
  EXPECT_THAT(log->laser_offset, IsNearly(Pose2(0.145, 0, 0), 1e-12));
}

TEST(ParseMinesLogTest, OdometryFromWheelTicks) {
  // Straight: one wheel turn on both wheels. Then in place: the wheels turn
  // half a turn in opposite directions. Then an arc.
  const Result<MinesLog> log =
      Parse(Line(0, 100, 200) + Line(1, 2100, 2200) + Line(2, 1100, 3200) + Line(3, 3100, 7200));
  ASSERT_THAT(log, IsOk());
  ASSERT_EQ(log->scans.size(), 4u);
  EXPECT_TRUE(log->scans[0].has_odometry);
  EXPECT_THAT(log->scans[0].odometry, IsNearly(Pose2::Identity(), 1e-12));
  EXPECT_THAT(log->scans[1].odometry, IsNearly(Pose2(kWheelTurn, 0, 0), 1e-12));
  const double spin = kWheelTurn / 0.33;  // (dr - dl) / (2 half_axle), dr = -dl = half a turn.
  EXPECT_THAT(log->scans[2].odometry, IsNearly(Pose2(kWheelTurn, 0, spin), 1e-12));
  // The laser rides 145 mm ahead of the axle.
  EXPECT_THAT(log->scans[2].pose, IsNearly(log->scans[2].odometry * Pose2(0.145, 0, 0), 1e-12));

  // Arc: left 1 turn, right 2 turns -> radius R about the centre on the left.
  const double dl = kWheelTurn, dr = 2 * kWheelTurn;
  const double dtheta = (dr - dl) / 0.33;
  const double radius = 0.5 * (dl + dr) / dtheta;
  const Pose2 arc(radius * std::sin(dtheta), radius * (1 - std::cos(dtheta)), dtheta);
  EXPECT_THAT(log->scans[3].odometry, IsNearly(log->scans[2].odometry * arc, 1e-12));
}

TEST(ParseMinesLogTest, ErrorsNameLineAndColumn) {
  std::string short_line = Line(0, 0, 0);
  short_line.resize(short_line.size() / 2);
  EXPECT_THAT(
      Parse(Line(0, 0, 0) + short_line + "\n"),
      StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("exp.dat:2"), HasSubstr("truncated"))));
  EXPECT_THAT(Parse(Line(0, 0, 0, 1000, 5, "12.5")),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("exp.dat:1"), HasSubstr("column 30"),
                                                    HasSubstr("range 6"), HasSubstr("12.5"))));
  EXPECT_THAT(
      Parse(Line(0, 0, 0, 1000, 681, "-7")),
      StatusIs(StatusCode::kOutOfRange, AllOf(HasSubstr("column 706"), HasSubstr("negative"))));
  std::string bad_time = Line(0, 0, 0);
  bad_time[0] = 'x';
  EXPECT_THAT(Parse(bad_time), StatusIs(StatusCode::kDataLoss,
                                        AllOf(HasSubstr("column 1"), HasSubstr("timestamp"))));
  EXPECT_THAT(
      Parse("1 2 3e4 5" + Line(0, 0, 0).substr(11)),
      StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("column 3"), HasSubstr("left ticks"))));
}

// Issue 18: signed overflow in the tick deltas (UB found by a fuzzer), and
// timestamps / ranges that only fail later in another process.
TEST(ParseMinesLogTest, ImplausibleValuesAreRefused) {
  const int64_t huge = int64_t{1} << 62;
  EXPECT_THAT(
      Parse(Line(0, 0, 0) + Line(1, -huge, huge)),
      StatusIs(StatusCode::kOutOfRange, AllOf(HasSubstr("exp.dat:2"), HasSubstr("column 3"),
                                              HasSubstr("left ticks"), HasSubstr("implausible"))));
  EXPECT_THAT(
      Parse(Line(INT64_MAX, 0, 0)),
      StatusIs(StatusCode::kOutOfRange, AllOf(HasSubstr("column 1"), HasSubstr("timestamp"))));
  EXPECT_THAT(Parse(Line(0, 0, 0, 1000, 3, "99999999999")),
              StatusIs(StatusCode::kOutOfRange,
                       AllOf(HasSubstr("range 4"), HasSubstr("implausible range"))));
  MinesLogOptions options;
  options.max_line_bytes = 1000;
  std::istringstream in(Line(0, 0, 0));
  EXPECT_THAT(ParseMinesLog(in, "exp.dat", options),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("longer than 1000 bytes")));
}

TEST(ReadMinesLogTest, RefusesFoldersAndDevices) {
  EXPECT_THAT(ReadMinesLog(::cartomatic::testing::TempDir()),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("folder")));
  EXPECT_THAT(ReadMinesLog("/dev/null"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("/dev/null")));
}

TEST(ReadMinesLogTest, MissingFileIsNotFound) {
  EXPECT_THAT(ReadMinesLog(::cartomatic::testing::TempDir() + "/none.dat"),
              StatusIs(StatusCode::kNotFound, HasSubstr("none.dat")));
}

TEST(ReadMinesLogTest, Exp2) {
  CARTO_REQUIRE_DATA_FILE(path, "slam/mines-exp2.dat");
  const Result<MinesLog> log = ReadMinesLog(path);
  ASSERT_THAT(log, IsOk());
  ASSERT_EQ(log->scans.size(), 641u);  // One line per scan.
  double length = 0.0;
  for (size_t k = 0; k < log->scans.size(); ++k) {
    const LogScan& scan = log->scans[k];
    ASSERT_EQ(scan.laser.ranges.size(), 682u);
    if (k == 0) continue;
    const LogScan& prev = log->scans[k - 1];
    ASSERT_GT(scan.timestamp, prev.timestamp) << "line " << k + 1;
    length += (scan.odometry.translation() - prev.odometry.translation()).norm();
  }
  // About 10 Hz over 63 s.
  EXPECT_NEAR(log->scans.back().timestamp - log->scans.front().timestamp, 63.2, 0.5);
  // Summing |(dl + dr) / 2| over the tick deltas gives 44.50 m travelled (43.17 m
  // net: the rover backs up at times); chords of the arcs are barely shorter.
  EXPECT_NEAR(length, 44.50, 0.05);
}

}  // namespace
}  // namespace cartomatic::io
