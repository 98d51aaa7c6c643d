#include "shared/dds/conversions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "shared/core/remission.h"
#include "shared/dds/counters.h"
#include "shared/testing/matchers.h"

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsNearly;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

LaserScan MakeScan(int beams = 5) {
  LaserScan scan;
  scan.stamp = Time(std::chrono::microseconds(123456));
  scan.angle_min = -1.0;
  scan.angle_increment = 0.05;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  for (int k = 0; k < beams; ++k) scan.ranges.push_back(1.0f + 0.25f * static_cast<float>(k));
  return scan;
}

MessageLimits Fleet(int robots) {
  MessageLimits limits;
  limits.max_robots = robots;
  return limits;
}

TEST(LaserScanConversion, RoundTrips) {
  const LaserScan scan = MakeScan();
  const auto msg = ToMessage(3, scan);
  auto back = FromMessage(msg.get(), Fleet(4));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->robot_id, 3);
  EXPECT_EQ(back->data.stamp, scan.stamp);
  EXPECT_DOUBLE_EQ(back->data.angle_min, scan.angle_min);
  EXPECT_DOUBLE_EQ(back->data.angle_increment, scan.angle_increment);
  EXPECT_FLOAT_EQ(back->data.range_min, 0.1f);
  EXPECT_EQ(back->data.ranges, scan.ranges);
}

TEST(LaserScanConversion, IntensitiesRoundTripAndAreChecked) {
  LaserScan scan = MakeScan();
  scan.intensities = {0.0f, 12.5f, 4000.0f, 7.0f, 100.0f};
  const auto msg = ToMessage(3, scan);
  auto back = FromMessage(msg.get(), Fleet(4));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->data.intensities, scan.intensities);
  auto bad = ToMessage(3, scan);
  bad->intensities._buffer[1] = -1.0f;
  EXPECT_THAT(FromMessage(bad.get(), Fleet(4)),
              StatusIs(StatusCode::kDataLoss, HasSubstr("intensity[1]")));
  scan.intensities.pop_back();
  EXPECT_THAT(FromMessage(ToMessage(3, scan).get(), Fleet(4)),
              StatusIs(StatusCode::kDataLoss, HasSubstr("4 intensities for 5 ranges")));
}

TEST(KeyframeConversion, IntensitiesTravelAsLogCodes) {
  Keyframe kf;
  kf.scan = MakeScan();
  kf.scan.intensities = {0.0f, 12.5f, 4000.0f, 7.0f, 100.0f};
  const auto msg = ToMessage(2, kf);
  ASSERT_EQ(msg->intensities._length, 5u);
  EXPECT_EQ(msg->intensities._buffer[0], kNoIntensity);
  auto back = FromMessage(msg.get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  ASSERT_EQ(back->data.scan.intensities.size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(back->data.scan.intensities[k], kf.scan.intensities[k],
                0.02 * kf.scan.intensities[k])
        << k;
  }
  kf.scan.intensities.clear();
  auto none = FromMessage(ToMessage(2, kf).get(), Fleet(3));
  ASSERT_THAT(none, IsOk());
  EXPECT_TRUE(none->data.scan.intensities.empty());
}

TEST(LaserScanConversion, RejectsMalformedScans) {
  const MessageLimits limits = Fleet(4);
  {
    auto msg = ToMessage(3, MakeScan(20));
    msg->ranges._buffer[17] = kNaN;
    EXPECT_THAT(FromMessage(msg.get(), limits),
                StatusIs(StatusCode::kDataLoss, "LaserScan robot 3: range[17] is NaN"));
  }
  {
    auto msg = ToMessage(3, MakeScan());
    msg->ranges._buffer[2] = std::numeric_limits<float>::infinity();
    EXPECT_THAT(FromMessage(msg.get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("range[2] is infinite")));
  }
  {
    auto msg = ToMessage(3, MakeScan());
    msg->ranges._buffer[1] = -1.0f;
    EXPECT_THAT(FromMessage(msg.get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("range[1] = -1 is negative")));
  }
  EXPECT_THAT(FromMessage(ToMessage(3, MakeScan(0)).get(), limits),
              StatusIs(StatusCode::kDataLoss, "LaserScan robot 3: empty scan"));
  {
    LaserScan scan = MakeScan();
    scan.angle_increment = 0.0;
    EXPECT_THAT(FromMessage(ToMessage(3, scan).get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("angle_increment is 0")));
    scan.angle_increment = std::nan("");
    EXPECT_THAT(FromMessage(ToMessage(3, scan).get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("angle_increment is NaN")));
  }
  {
    LaserScan scan = MakeScan();
    scan.range_max = 0.05;
    EXPECT_THAT(FromMessage(ToMessage(3, scan).get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("range_max 0.05 <= range_min 0.1")));
  }
  {
    LaserScan scan = MakeScan(100);
    scan.angle_increment = 0.1;  // 9.9 rad.
    EXPECT_THAT(FromMessage(ToMessage(3, scan).get(), limits),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("span more than a turn")));
  }
  {
    MessageLimits few = limits;
    few.max_scan_beams = 4;
    EXPECT_THAT(FromMessage(ToMessage(3, MakeScan()).get(), few),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("5 beams, more than 4")));
  }
  EXPECT_THAT(FromMessage(ToMessage(7, MakeScan()).get(), limits),
              StatusIs(StatusCode::kOutOfRange, "LaserScan: unknown robot id 7 (fleet of 4)"));
  EXPECT_THAT(FromMessage(ToMessage(-1, MakeScan()).get(), MessageLimits{}),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("unknown robot id -1")));
  // Without a fleet size any non-negative id is accepted.
  EXPECT_THAT(FromMessage(ToMessage(70, MakeScan()).get(), MessageLimits{}), IsOk());
}

TEST(SensorConversions, OdometryBatteryProximityRoundTripAndValidate) {
  const MessageLimits limits = Fleet(2);
  TrackOdometry odo;
  odo.stamp = Time(std::chrono::microseconds(5));
  odo.left_ticks = -123456789012;
  odo.right_ticks = 42;
  odo.left_speed = 0.4;
  odo.right_speed = -0.3;
  auto odo_back = FromMessage(ToMessage(1, odo).get(), limits);
  ASSERT_THAT(odo_back, IsOk());
  EXPECT_EQ(odo_back->data.left_ticks, odo.left_ticks);
  EXPECT_EQ(odo_back->data.right_ticks, 42);
  EXPECT_DOUBLE_EQ(odo_back->data.right_speed, -0.3);
  odo.left_speed = 50.0;
  EXPECT_THAT(FromMessage(ToMessage(1, odo).get(), limits),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("TrackOdometry robot 1: left_speed")));

  BatteryState battery;
  battery.voltage = 24.1;
  battery.state_of_charge = 0.8;
  battery.current = 3.0;
  auto bat_back = FromMessage(ToMessage(0, battery).get(), limits);
  ASSERT_THAT(bat_back, IsOk());
  EXPECT_NEAR(bat_back->data.voltage, 24.1, 1e-5);
  battery.state_of_charge = 1.5;
  EXPECT_THAT(FromMessage(ToMessage(0, battery).get(), limits),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("state_of_charge = 1.5")));

  ProximityReading prox;
  prox.range_min = 0.03;
  prox.range_max = 3.0;
  prox.sonar_ranges = {0.5f, 3.0f, 1.25f, 0.03f};
  prox.bumper_pressed = true;
  auto prox_back = FromMessage(ToMessage(1, prox).get(), limits);
  ASSERT_THAT(prox_back, IsOk());
  EXPECT_EQ(prox_back->data.sonar_ranges, prox.sonar_ranges);
  EXPECT_TRUE(prox_back->data.bumper_pressed);
  prox.sonar_ranges[2] = kNaN;
  EXPECT_THAT(FromMessage(ToMessage(1, prox).get(), limits),
              StatusIs(StatusCode::kDataLoss, "Proximity robot 1: sonar_ranges[2] is NaN"));
}

TEST(TrackCommandConversion, RoundTripsAndRejectsNaN) {
  auto back =
      FromMessage(ToMessage(1, TrackCommand{TimeFromSeconds(2.0), 0.5, -0.5}).get(), Fleet(2));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->data.stamp, TimeFromSeconds(2.0));
  EXPECT_DOUBLE_EQ(back->data.left_speed, 0.5);
  EXPECT_THAT(FromMessage(ToMessage(1, TrackCommand{Time(), std::nan(""), 0.0}).get(), Fleet(2)),
              StatusIs(StatusCode::kDataLoss, "TrackCommand robot 1: left_speed is NaN"));
}

RobotStatus MakeStatus() {
  RobotStatus s;
  s.robot = 2;
  s.stamp = TimeFromSeconds(12.5);
  s.pose = Pose2(1.5, -2.0, 0.7);
  s.linear_velocity = 0.3;
  s.state_of_charge = 0.75;
  s.mode = RobotMode::kReturning;
  s.target = Eigen::Vector2d(4.0, 5.0);
  s.path = {Eigen::Vector2d(1.5, -2.0), Eigen::Vector2d(3.0, 1.0), Eigen::Vector2d(4.0, 5.0)};
  s.distance = 17.25;
  s.frontiers = 9;
  s.dropped_samples = 3;
  s.detail = "heading home";
  s.localisation = LocalisationState::kLost;
  s.localisation_quality = 0.25;
  return s;
}

TEST(RobotStateConversion, RoundTrips) {
  const RobotStatus s = MakeStatus();
  auto back = FromMessage(ToMessage(s).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->robot, 2);
  EXPECT_EQ(back->stamp, s.stamp);
  EXPECT_THAT(back->pose, IsNearly(s.pose, 1e-12));
  EXPECT_EQ(back->mode, RobotMode::kReturning);
  ASSERT_TRUE(back->target.has_value());
  EXPECT_EQ(*back->target, *s.target);
  EXPECT_DOUBLE_EQ(back->distance, 17.25);
  EXPECT_DOUBLE_EQ(back->state_of_charge, 0.75);
  EXPECT_EQ(back->path, s.path);
  EXPECT_EQ(back->frontiers, 9);
  EXPECT_EQ(back->dropped_samples, 3u);
  EXPECT_EQ(back->detail, "heading home");
  EXPECT_EQ(RobotModeName(back->mode), "returning");
  EXPECT_EQ(back->keyframes_recorded, 0u);
  RobotStatus with_keyframes = s;
  with_keyframes.keyframes_recorded = 1234;
  back = FromMessage(ToMessage(with_keyframes).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->keyframes_recorded, 1234u);
  EXPECT_EQ(back->localisation, LocalisationState::kLost);
  EXPECT_DOUBLE_EQ(back->localisation_quality, 0.25);
}

// Issue 14 §3.
TEST(RobotStateConversion, CarriesTheCalibration) {
  RobotStatus s = MakeStatus();
  s.calibration = CalibrationState::kOk;
  s.calibration_residual = 0.004;
  auto back = FromMessage(ToMessage(s).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->calibration, CalibrationState::kOk);
  EXPECT_NEAR(back->calibration_residual, 0.004, 1e-7);
  EXPECT_EQ(CalibrationStateName(back->calibration), "ok");
  auto msg = ToMessage(s);
  msg->calibration = 9;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "RobotState robot 2: unknown calibration 9"));
}

TEST(RobotStateConversion, RejectsAnUnknownLocalisationState) {
  auto msg = ToMessage(MakeStatus());
  msg->localisation = 7;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "RobotState robot 2: unknown localisation 7"));
}

TEST(RobotStateConversion, BoundsPathAndDetail) {
  RobotStatus s = MakeStatus();
  s.path.clear();
  for (int i = 0; i < 1000; ++i) s.path.emplace_back(i, -i);
  s.detail = std::string(300, 'x');
  auto back = FromMessage(ToMessage(s).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  ASSERT_EQ(back->path.size(), kMaxPathPoints);
  EXPECT_EQ(back->path.front(), Eigen::Vector2d(0, 0));
  EXPECT_EQ(back->path.back(), Eigen::Vector2d(999, -999));
  EXPECT_EQ(back->detail.size(), kMaxDetailLength);
}

TEST(RobotStateConversion, RejectsNaNPoseUnknownModeAndBadPath) {
  auto msg = ToMessage(MakeStatus());
  msg->x = std::nan("");
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "RobotState robot 2: pose x is NaN"));
  msg->x = 0.0;
  msg->mode = 42;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "RobotState robot 2: unknown mode 42"));
  msg->mode = cartomatic_msgs_ROBOT_MODE_STUCK;
  msg->path._buffer[1].y = kNaN;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "RobotState robot 2: path[1].y is NaN"));
  msg->path._buffer[1].y = 0.0f;
  msg->battery_soc = -0.5f;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("battery_soc")));
  msg->battery_soc = 0.5f;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(2)),
              StatusIs(StatusCode::kOutOfRange, "RobotState: unknown robot id 2 (fleet of 2)"));
}

MapTile MakeTile() {
  MapTile tile;
  tile.key = TileKey{-3, 7};
  tile.level = 1;
  tile.version = 99;
  tile.resolution = 0.1;
  tile.cells.fill(kUnknownCell);
  for (int k = 0; k < 64; ++k) tile.cells[k * 65] = 100;  // A diagonal wall.
  return tile;
}

// A hand-made zlib tile payload of n bytes.
Sample<cartomatic_msgs_MapTile> ZlibTileOf(size_t n) {
  std::vector<uint8_t> raw(n, 0);
  std::vector<uint8_t> packed(compressBound(n));
  uLongf size = packed.size();
  EXPECT_EQ(compress2(packed.data(), &size, raw.data(), n, 6), Z_OK);
  auto msg = ToMessage(1, MakeTile(), TileEncoding::kRaw);
  msg->encoding = cartomatic_msgs_TILE_ENCODING_ZLIB;
  AssignSequence(&msg->data, std::span<const uint8_t>(packed.data(), size));
  return msg;
}

TEST(MapTileConversion, CompressesAndRoundTrips) {
  const MapTile tile = MakeTile();
  const auto msg = ToMessage(1, tile);
  EXPECT_EQ(msg->encoding, cartomatic_msgs_TILE_ENCODING_ZLIB);
  EXPECT_LT(msg->data._length, 400u);  // 4096 mostly-unknown cells.
  auto back = FromMessage(msg.get(), Fleet(2));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->robot_id, 1);
  EXPECT_EQ(back->data.key, tile.key);
  EXPECT_EQ(back->data.level, 1);
  EXPECT_EQ(back->data.version, 99u);
  EXPECT_DOUBLE_EQ(back->data.resolution, static_cast<float>(0.1));
  EXPECT_EQ(back->data.cells, tile.cells);

  auto raw = FromMessage(ToMessage(1, tile, TileEncoding::kRaw).get(), Fleet(2));
  ASSERT_THAT(raw, IsOk());
  EXPECT_EQ(raw->data.cells, tile.cells);
}

TEST(MapTileConversion, NeverSendsMoreThanRaw) {
  MapTile tile = MakeTile();
  std::mt19937 rng(1);
  for (auto& c : tile.cells) c = static_cast<uint8_t>(rng() % 101);
  const auto msg = ToMessage(1, tile);
  EXPECT_LT(msg->data._length, static_cast<uint32_t>(kTileCells));
  auto back = FromMessage(msg.get(), Fleet(2));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->data.cells, tile.cells);
  // Bytes that do not deflate go raw.
  for (auto& c : tile.cells) c = static_cast<uint8_t>(rng());
  const auto raw = ToMessage(1, tile);
  EXPECT_EQ(raw->encoding, cartomatic_msgs_TILE_ENCODING_RAW);
  EXPECT_EQ(raw->data._length, static_cast<uint32_t>(kTileCells));
}

TEST(MapTileConversion, RejectsMalformedTiles) {
  const MessageLimits limits = Fleet(2);
  EXPECT_THAT(FromMessage(ZlibTileOf(4095).get(), limits),
              StatusIs(StatusCode::kDataLoss,
                       "MapTile robot 1 tile (-3,7) level 1: 4095 cells after inflate, expected "
                       "4096"));
  EXPECT_THAT(FromMessage(ZlibTileOf(4097).get(), limits),
              StatusIs(StatusCode::kDataLoss, HasSubstr(": 4097 cells after inflate")));
  EXPECT_THAT(FromMessage(ZlibTileOf(100000).get(), limits),
              StatusIs(StatusCode::kDataLoss, HasSubstr("more than 4096 cells after inflate")));
  {
    auto msg = ZlibTileOf(4096);
    msg->data._length -= 4;  // Cut the stream.
    EXPECT_THAT(FromMessage(msg.get(), limits), StatusIs(StatusCode::kDataLoss, HasSubstr("zlib")));
    msg->data._buffer[0] = 0x00;  // Not a zlib header.
    EXPECT_THAT(FromMessage(msg.get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("corrupt zlib data")));
  }
  {
    auto msg = ToMessage(1, MakeTile(), TileEncoding::kRaw);
    msg->data._length = 100;
    EXPECT_THAT(FromMessage(msg.get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("100 raw cells, expected 4096")));
  }
  {
    auto msg = ToMessage(1, MakeTile(), TileEncoding::kRaw);
    msg->data._buffer[5] = 180;
    EXPECT_THAT(
        FromMessage(msg.get(), limits),
        StatusIs(StatusCode::kDataLoss, HasSubstr("cell[5] = 180, expected 0..100 or 255")));
    msg->data._buffer[5] = 0;
    msg->encoding = 9;
    EXPECT_THAT(FromMessage(msg.get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("unknown encoding 9")));
    msg->encoding = cartomatic_msgs_TILE_ENCODING_RAW;
    msg->resolution = 0.0f;
    EXPECT_THAT(FromMessage(msg.get(), limits),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("resolution 0")));
    msg->resolution = kNaN;
    EXPECT_THAT(FromMessage(msg.get(), limits),
                StatusIs(StatusCode::kDataLoss, HasSubstr("resolution is NaN")));
  }
}

TEST(KeyframeConversion, RangesTravelAsMillimetres) {
  Keyframe kf;
  kf.seq = 41;
  kf.pose = Pose2(3.0, 4.0, -1.0);
  kf.sensor_in_robot = Pose2(0.12, -0.01, 0.02);
  kf.scan = MakeScan();
  kf.stamp = kf.scan.stamp;
  kf.scan.ranges = {1.2344f, 0.0f, 30.0f, 45.0f, kNaN};  // return, invalid, no return x2, NaN.
  const auto msg = ToMessage(2, kf);
  EXPECT_THAT(std::vector<uint16_t>(msg->ranges_mm._buffer, msg->ranges_mm._buffer + 5),
              ElementsAre(1234, 0, 30000, 30000, 0));
  auto back = FromMessage(msg.get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->robot_id, 2);
  EXPECT_EQ(back->data.seq, 41u);
  EXPECT_THAT(back->data.pose, IsNearly(kf.pose, 1e-12));
  EXPECT_THAT(back->data.sensor_in_robot, IsNearly(kf.sensor_in_robot, 1e-12));
  EXPECT_EQ(back->data.stamp, kf.stamp);
  EXPECT_NEAR(back->data.scan.ranges[0], 1.234f, 1e-6);
  EXPECT_FALSE(back->data.scan.IsReturn(1));
  EXPECT_FALSE(back->data.scan.IsReturn(2));
  EXPECT_FALSE(back->data.scan.IsReturn(4));

  auto bad = ToMessage(2, kf);
  bad->theta = std::nan("");
  EXPECT_THAT(FromMessage(bad.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "Keyframe robot 2 seq 41: pose theta is NaN"));
  bad = ToMessage(2, kf);
  bad->sensor_x = 40.0;
  EXPECT_THAT(FromMessage(bad.get(), Fleet(3)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("Keyframe robot 2 seq 41: sensor_x")));
  kf.scan.ranges.clear();
  EXPECT_THAT(FromMessage(ToMessage(2, kf).get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, HasSubstr("empty scan")));
}

TEST(MissionCommandConversion, RoundTripsAndValidates) {
  MissionCommand cmd;
  cmd.mission_id = 12;
  cmd.kind = MissionCommandKind::kStopRobot;
  cmd.robot = 1;
  cmd.time_limit = std::chrono::minutes(30);
  cmd.strategy = "minpos";
  cmd.stamp = TimeFromSeconds(3);
  auto back = FromMessage(ToMessage(cmd).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->mission_id, 12u);
  EXPECT_EQ(back->kind, MissionCommandKind::kStopRobot);
  EXPECT_EQ(back->robot, 1);
  EXPECT_EQ(back->strategy, "minpos");
  EXPECT_EQ(back->time_limit, std::chrono::minutes(30));
  EXPECT_EQ(back->stamp, cmd.stamp);

  // No time limit and no strategy travel as 0 and "" and come back as none.
  auto plain = FromMessage(ToMessage(MissionCommand{}).get(), Fleet(3));
  ASSERT_THAT(plain, IsOk());
  EXPECT_FALSE(plain->time_limit.has_value());
  EXPECT_FALSE(plain->strategy.has_value());
  EXPECT_EQ(plain->robot, kAllRobots);

  cmd.robot = kAllRobots;
  EXPECT_THAT(FromMessage(ToMessage(cmd).get(), Fleet(3)), IsOk());
  cmd.robot = 5;
  EXPECT_THAT(FromMessage(ToMessage(cmd).get(), Fleet(3)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("unknown robot id 5")));
  cmd.robot = -2;
  EXPECT_THAT(FromMessage(ToMessage(cmd).get(), Fleet(3)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("unknown robot id -2")));
  auto msg = ToMessage(MissionCommand{});
  msg->command = 7;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "MissionCommand 0: unknown command 7"));
  cmd.robot = 0;
  cmd.strategy = std::string(100, 's');
  auto truncated = FromMessage(ToMessage(cmd).get(), Fleet(3));
  ASSERT_THAT(truncated, IsOk());
  EXPECT_EQ(truncated->strategy.value_or("").size(), kMaxStrategyLength);
}

// Issue 17 §6: a place command carries its request number, point and heading.
TEST(MissionCommandConversion, PlaceRoundTripsAndIsGuarded) {
  MissionCommand place = MissionCommand::Of(MissionCommandKind::kPlace);
  place.place = StartPlacement{7, Eigen::Vector2d(3.5, -8.25), 1.5};
  auto back = FromMessage(ToMessage(place).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->kind, MissionCommandKind::kPlace);
  ASSERT_TRUE(back->place.has_value());
  EXPECT_EQ(back->place->id, 7u);
  EXPECT_EQ(back->place->point, Eigen::Vector2d(3.5, -8.25));
  EXPECT_EQ(back->place->heading, 1.5);
  place.place->heading.reset();  // A pick without a heading.
  back = FromMessage(ToMessage(place).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  EXPECT_FALSE(back->place->heading.has_value());

  auto msg = ToMessage(place);
  msg->place_x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "MissionCommand 0 place: pose x is NaN"));
  msg = ToMessage(place);
  msg->place_y = 1e9;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("pose y")));
  msg = ToMessage(place);
  msg->place_has_heading = true;
  msg->place_heading = std::numeric_limits<double>::infinity();
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, HasSubstr("pose theta is infinite")));
  msg = ToMessage(place);
  msg->place_id = 0;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, HasSubstr("without a request number")));
  msg = ToMessage(place);
  msg->mission_id = 4;
  EXPECT_THAT(FromMessage(msg.get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, HasSubstr("must have mission id 0")));
  // Another command with a placement is malformed, not a placement.
  MissionCommand start = MissionCommand::Of(MissionCommandKind::kStart);
  start.mission_id = 2;
  start.place = StartPlacement{3, Eigen::Vector2d(1, 1), std::nullopt};
  EXPECT_THAT(FromMessage(ToMessage(start).get(), Fleet(3)),
              StatusIs(StatusCode::kDataLoss, "MissionCommand 2: start command with a placement"));
}

TEST(GroundTruthAndClockConversion, RoundTripAndValidate) {
  auto gt =
      FromMessage(ToMessage(0, StampedPose{TimeFromSeconds(1), Pose2(1, 2, 3)}).get(), Fleet(1));
  ASSERT_THAT(gt, IsOk());
  EXPECT_THAT(gt->data.pose, IsNearly(Pose2(1, 2, 3), 1e-12));
  EXPECT_THAT(FromMessage(ToMessage(0, StampedPose{Time(), Pose2(1e9, 0, 0)}).get(), Fleet(1)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("pose x")));

  auto clock = FromMessage(ToMessage(SimClockState{TimeFromSeconds(9), 4.0, true}).get(), {});
  ASSERT_THAT(clock, IsOk());
  EXPECT_EQ(clock->stamp, TimeFromSeconds(9));
  EXPECT_DOUBLE_EQ(clock->speed_factor, 4.0);
  EXPECT_TRUE(clock->paused);
  EXPECT_THAT(FromMessage(ToMessage(SimClockState{Time(), -1.0, false}).get(), {}),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("speed_factor")));
}

// harden5 (issue 18 §3): a stamp near INT64_MAX microseconds passed every
// check, and the station's `stamp + pose_period` then overflowed (UB); a
// stamp 1e10 s ahead is also the station's mission clock jumping centuries.
TEST(StampConversion, StampsBeyondTheLogsLimitAreRefusedOnEveryTopic) {
  const int64_t edge = 10'000'000'000'000'000;  // 1e10 s.
  for (const int64_t stamp : {edge + 1, -edge - 1, INT64_MAX, INT64_MIN}) {
    SCOPED_TRACE(stamp);
    const Time t{Duration(stamp)};
    LaserScan scan = MakeScan();
    scan.stamp = t;
    EXPECT_THAT(FromMessage(ToMessage(0, scan).get(), Fleet(1)),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("LaserScan: stamp")));
    RobotStatus status = MakeStatus();
    status.stamp = t;
    EXPECT_THAT(FromMessage(ToMessage(status).get(), Fleet(3)),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("RobotState: stamp")));
    EXPECT_THAT(FromMessage(ToMessage(0, StampedPose{t, Pose2(1, 2, 3)}).get(), Fleet(1)),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("beyond +-1e10 s")));
    EXPECT_THAT(FromMessage(ToMessage(SimClockState{t, 1.0, false}).get(), {}),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("SimClock: stamp")));
  }
  LaserScan scan = MakeScan();
  scan.stamp = Time(Duration(edge));
  EXPECT_THAT(FromMessage(ToMessage(0, scan).get(), Fleet(1)), IsOk());
  scan.stamp = Time(Duration(-edge));
  EXPECT_THAT(FromMessage(ToMessage(0, scan).get(), Fleet(1)), IsOk());
}

// harden5 (issue 18 §3): a RobotState detail that is not UTF-8 (any
// participant can send one) reached the runner's summary.json, whose dump()
// throws type_error 316 on it; and a long detail was cut inside a character.
TEST(RobotStateConversion, DetailIsAlwaysUtf8) {
  RobotStatus s = MakeStatus();
  s.detail = "stuck \xff\xfe at \xC3\xA9tage \xED\xA0\x80 \xF0\x9F\x98";
  auto back = FromMessage(ToMessage(s).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  const std::string r = "\xEF\xBF\xBD";
  EXPECT_EQ(back->detail, "stuck " + r + r + " at \xC3\xA9tage " + r + r + r + " " + r + r + r);
  EXPECT_NO_THROW(nlohmann::json(back->detail).dump());
  s.detail = std::string(kMaxDetailLength - 1, 'x') + "\xC3\xA9";  // Cut inside the é.
  back = FromMessage(ToMessage(s).get(), Fleet(3));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->detail, std::string(kMaxDetailLength - 1, 'x'));
}

TEST(DropCounter, CountsPerTopicWithLastError) {
  DropCounter drops;
  drops.Count("cartomatic/LaserScan", DataLossError("LaserScan robot 1: empty scan"));
  drops.Count("cartomatic/LaserScan", DataLossError("LaserScan robot 1: range[3] is NaN"));
  drops.Count("cartomatic/MapTile", DataLossError("MapTile: bad"));
  EXPECT_EQ(drops.count("cartomatic/LaserScan"), 2u);
  EXPECT_EQ(drops.count("cartomatic/Keyframe"), 0u);
  EXPECT_EQ(drops.total(), 3u);
  EXPECT_THAT(drops.Snapshot().at("cartomatic/LaserScan").last_error, HasSubstr("range[3] is NaN"));
  EXPECT_THAT(drops.Summary(), HasSubstr("cartomatic/MapTile: 1 (last: DATA_LOSS: MapTile: bad)"));
}

TEST(BytesCounter, SumsSamplesAndBytes) {
  BytesCounter bytes;
  bytes.Add("a", 10);
  bytes.Add("a", 5);
  bytes.Add("b", 1);
  EXPECT_EQ(bytes.Of("a").samples, 2u);
  EXPECT_EQ(bytes.Of("a").bytes, 15u);
  EXPECT_EQ(bytes.Total().bytes, 16u);
  EXPECT_EQ(bytes.Total().samples, 3u);
}

TEST(KeyframeRequestConversion, RoundTrips) {
  const KeyframeRequest request{1, {{0, 3}, {10, 1}, {4000000000u, 294967296u}}};
  auto back = FromMessage(ToMessage(request, Time(std::chrono::seconds(5))).get(), Fleet(2));
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->robot, 1);
  EXPECT_EQ(back->ranges, request.ranges);
  auto empty = FromMessage(ToMessage(KeyframeRequest{0, {}}, Time()).get(), Fleet(2));
  ASSERT_THAT(empty, IsOk());
  EXPECT_TRUE(empty->ranges.empty());
}

TEST(KeyframeRequestConversion, MalformedRequestsAreNamed) {
  auto message = [](std::vector<SeqRange> ranges) {
    return ToMessage(KeyframeRequest{1, std::move(ranges)}, Time());
  };
  EXPECT_THAT(FromMessage(message({{0, 2}, {5, 0}}).get(), Fleet(2)),
              StatusIs(StatusCode::kDataLoss, "KeyframeRequest robot 1: ranges[1] is empty"));
  EXPECT_THAT(FromMessage(message({{0, 6}, {5, 2}}).get(), Fleet(2)),
              StatusIs(StatusCode::kDataLoss, HasSubstr("ranges[1] overlaps")));
  EXPECT_THAT(FromMessage(message({{4294967295u, 2}}).get(), Fleet(2)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("ends past seq 2^32")));
  EXPECT_THAT(FromMessage(message({{0, 1}}).get(), Fleet(1)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("unknown robot id 1")));
  // More ranges than the bound (a peer built with a larger one).
  Sample<cartomatic_msgs_KeyframeRequest> big = message({});
  std::vector<cartomatic_msgs_SeqRange> many(kMaxRequestRanges + 1);
  for (size_t k = 0; k < many.size(); ++k) many[k] = {static_cast<uint32_t>(2 * k), 1};
  AssignSequence(&big->ranges, std::span<const cartomatic_msgs_SeqRange>(many));
  EXPECT_THAT(FromMessage(big.get(), Fleet(2)),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("17 ranges, more than 16")));
}

}  // namespace
}  // namespace cartomatic::dds
