#include "gcs_server/station/store_rows.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "gcs_server/station/testing/wall_keyframe.h"

namespace cartomatic::gcs {
namespace {

using std::chrono::microseconds;

TEST(StoreRowsTest, SecondsAndBackIsTheIdentityOnTheClockGrid) {
  for (int64_t us :
       {int64_t{0}, int64_t{1}, int64_t{1234567}, int64_t{999999999}, int64_t{1797000012345678}}) {
    const Time t{microseconds(us)};
    EXPECT_EQ(TimeOfSeconds(ToSeconds(t)), t) << us << " us";
  }
}

TEST(StoreRowsTest, MissionRoundTripsThroughItsRow) {
  MissionInfo m;
  m.id = 7;
  m.state = MissionState::kFinished;
  m.robots = {0, 2};
  m.time_limit = std::chrono::seconds(600);
  m.strategy = "greedy";
  m.created = Time(std::chrono::milliseconds(1797000000123));
  m.started = Time(microseconds(12500001));
  m.ended = Time(microseconds(96400002));
  m.end = MissionEnd::kTimeLimit;
  m.explored_m2 = 231.5;
  m.coverage = 0.43;

  const MissionRow row = RowOfMission(m);
  EXPECT_EQ(row.state, "finished");
  EXPECT_EQ(row.end_reason, "time_limit");
  EXPECT_DOUBLE_EQ(row.time_limit_s, 600.0);
  EXPECT_EQ(row.created_wall_ms, 1797000000123);
  ASSERT_TRUE(row.started_t);
  EXPECT_DOUBLE_EQ(*row.started_t, 12.500001);

  Result<MissionInfo> back = MissionOfRow(row);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->id, m.id);
  EXPECT_EQ(back->state, m.state);
  EXPECT_EQ(back->robots, m.robots);
  EXPECT_EQ(back->time_limit, m.time_limit);
  EXPECT_EQ(back->strategy, m.strategy);
  EXPECT_EQ(back->created, m.created);
  EXPECT_EQ(back->started, m.started);
  EXPECT_EQ(back->ended, m.ended);
  EXPECT_EQ(back->elapsed, *m.ended - *m.started);  // Known from the row: it ended.
  EXPECT_EQ(back->end, m.end);
  EXPECT_EQ(back->explored_m2, m.explored_m2);
  EXPECT_EQ(back->coverage, m.coverage);

  MissionRow running;
  running.id = 8;
  running.started_t = 3.0;
  Result<MissionInfo> r = MissionOfRow(running);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->state, MissionState::kRunning);
  EXPECT_FALSE(r->end);
  EXPECT_EQ(r->elapsed, Duration::zero()) << "only the station knows how long it has run";
}

TEST(StoreRowsTest, UnknownNamesInARowAreDataLossNamingTheField) {
  MissionRow row;
  row.id = 4;
  row.state = "paused";
  Result<MissionInfo> bad_state = MissionOfRow(row);
  ASSERT_FALSE(bad_state.ok());
  EXPECT_EQ(bad_state.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(bad_state.status().message().find("mission 4"), std::string::npos);
  EXPECT_NE(bad_state.status().message().find("'state'"), std::string::npos);
  row.state = "aborted";
  row.end_reason = "bored";
  Result<MissionInfo> bad_end = MissionOfRow(row);
  ASSERT_FALSE(bad_end.ok());
  EXPECT_NE(bad_end.status().message().find("'end_reason'"), std::string::npos);
}

TEST(StoreRowsTest, KeyframeRangesAreStoredInMillimetres) {
  Keyframe k;
  k.seq = 42;
  k.stamp = Time(microseconds(5250000));
  k.pose = Pose2(1.5, -2.0, 0.3);
  k.sensor_in_robot = Pose2(0.12, -0.03, 0.02);  // A LIDAR off the robot's centre.
  k.scan.angle_min = -1.0;
  k.scan.angle_increment = 0.01;
  k.scan.range_min = 0.1;
  k.scan.range_max = 30.0;
  k.scan.ranges = {1.2345f, 0.05f, std::numeric_limits<float>::quiet_NaN(), 29.9f};

  const KeyframeRow row = RowOfKeyframe(3, 1, k);
  EXPECT_EQ(row.mission, 3);
  EXPECT_EQ(row.robot, 1);
  EXPECT_EQ(row.seq, 42u);
  EXPECT_DOUBLE_EQ(row.t, 5.25);
  ASSERT_EQ(row.ranges_mm.size(), 4u);
  EXPECT_EQ(row.ranges_mm[0], 1235) << "rounded to the nearest millimetre, as on DDS";
  EXPECT_EQ(row.ranges_mm[1], 0) << "below range_min: no valid return";
  EXPECT_EQ(row.ranges_mm[2], 0) << "not finite: no valid return";

  const Keyframe back = KeyframeOfRow(row);
  EXPECT_EQ(back.seq, k.seq);
  EXPECT_EQ(back.stamp, k.stamp);
  EXPECT_EQ(back.scan.stamp, k.stamp);
  EXPECT_EQ(back.pose.translation(), k.pose.translation());
  EXPECT_EQ(back.pose.theta(), k.pose.theta());
  EXPECT_EQ(row.sensor_in_robot.translation(), k.sensor_in_robot.translation());
  EXPECT_EQ(back.sensor_in_robot.translation(), k.sensor_in_robot.translation())
      << "the LIDAR's mount comes back (schema version 5)";
  EXPECT_EQ(back.sensor_in_robot.theta(), k.sensor_in_robot.theta());
  EXPECT_DOUBLE_EQ(back.scan.angle_min, k.scan.angle_min);
  EXPECT_DOUBLE_EQ(back.scan.angle_increment, k.scan.angle_increment);
  ASSERT_EQ(back.scan.ranges.size(), 4u);
  EXPECT_NEAR(back.scan.ranges[0], 1.2345f, 0.001);
  EXPECT_NEAR(back.scan.ranges[3], 29.9f, 0.001);
  EXPECT_FALSE(back.scan.IsReturn(1));
  EXPECT_FALSE(back.scan.IsReturn(2));
}

MapTile FilledTile(int tx, int ty, uint8_t fill) {
  MapTile tile;
  tile.key = {tx, ty};
  tile.resolution = 0.1;
  tile.cells.fill(fill);
  return tile;
}

TEST(StoreRowsTest, MosaicPlacesEachStoredTileByItsKey) {
  const std::vector<TileRow> rows = {
      RowOfTile(1, kGlobalLayer, mapping::VersionedTile{FilledTile(-1, 0, 0), 1.0}),
      RowOfTile(1, kGlobalLayer, mapping::VersionedTile{FilledTile(1, 2, 100), 2.0})};
  EXPECT_EQ(rows[1].layer, "global");
  EXPECT_EQ(TileOfRow(rows[1]).tile.key.ty, 2);
  EXPECT_DOUBLE_EQ(TileOfRow(rows[1]).t, 2.0);

  const Grid2D<uint8_t> mosaic = MosaicOfTileRows(rows);
  const double tile_m = kTileSize * 0.1;  // 6.4 m.
  EXPECT_DOUBLE_EQ(mosaic.limits().origin().x(), -tile_m);
  EXPECT_DOUBLE_EQ(mosaic.limits().origin().y(), 0.0);
  EXPECT_EQ(mosaic.limits().width(), 3 * kTileSize);
  EXPECT_EQ(mosaic.limits().height(), 3 * kTileSize);
  auto at = [&](double x, double y) { return mosaic.at(mosaic.limits().WorldToCell({x, y})); };
  EXPECT_EQ(at(-0.05, 0.05), 0);                        // Tile (-1, 0): free.
  EXPECT_EQ(at(tile_m + 0.05, 2 * tile_m + 6.3), 100);  // Tile (1, 2): occupied.
  EXPECT_EQ(at(0.05, 0.05), kUnknownCell);              // Tile (0, 0) was never stored.
}

// Issue 14 §4: an RGB-D keyframe and back is the identity (its stamp on the
// microsecond grid, its mount to the bit); a row whose frame is wrong is
// DataLoss naming the keyframe.
TEST(StoreRowsTest, RgbdKeyframeRoundTripsThroughItsRow) {
  RgbdKeyframe k = testing::WallKeyframe(7, Pose2(1.0, -2.0, 0.3), 3.0, 12.345678);
  k.camera_in_robot = k.camera_in_robot * Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY());
  k.lidar_keyframe_seq = 41;
  const RgbdKeyframeRow row = RowOfRgbdKeyframe(5, 2, k);
  EXPECT_EQ(row.mission, 5);
  EXPECT_EQ(row.robot, 2);
  Result<RgbdKeyframe> back = RgbdKeyframeOfRow(row);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->seq, 7u);
  EXPECT_EQ(back->lidar_keyframe_seq, 41u);
  EXPECT_EQ(back->frame.stamp, k.frame.stamp);
  EXPECT_EQ(back->pose.x(), k.pose.x());
  EXPECT_EQ(back->pose.theta(), k.pose.theta());
  EXPECT_TRUE(back->camera_in_robot.matrix() == k.camera_in_robot.matrix());
  EXPECT_EQ(back->frame.intrinsics.fx, k.frame.intrinsics.fx);
  EXPECT_EQ(back->frame.intrinsics.width, 80);
  EXPECT_EQ(back->frame.depth_mm, k.frame.depth_mm);
  EXPECT_EQ(back->frame.rgb, k.frame.rgb);

  RgbdKeyframeRow wrong = row;
  wrong.depth_mm.resize(10);
  Result<RgbdKeyframe> refused = RgbdKeyframeOfRow(wrong);
  EXPECT_EQ(refused.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(refused.status().message().find("keyframe 7 of robot 2"), std::string::npos)
      << refused.status().ToString();
}

}  // namespace
}  // namespace cartomatic::gcs
