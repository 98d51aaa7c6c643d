#include "shared/mapping/global_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "shared/mapping/grid_tiles.h"

namespace cartomatic::mapping {
namespace {

// A scan from `pose` inside the axis-aligned room [0, w] x [0, h] whose wall
// x = w is open for y in (door_lo, door_hi): beams through the opening return nothing.
LaserScan RoomScan(const Pose2& pose, double w, double h, double door_lo = 1e9,
                   double door_hi = -1e9) {
  LaserScan scan;
  scan.angle_min = -M_PI;
  scan.angle_increment = 2 * M_PI / 720;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  const Eigen::Vector2d p = pose.translation();
  for (int k = 0; k < 720; ++k) {
    const double a = pose.theta() + scan.BeamAngle(k);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = 1e9;
    bool through_door = false;
    auto consider = [&](double t, bool door) {
      if (t > 1e-9 && t < best) {
        best = t;
        through_door = door;
      }
    };
    if (d.x() > 1e-12) {
      const double t = (w - p.x()) / d.x();
      const double y = p.y() + t * d.y();
      consider(t, y > door_lo && y < door_hi);
    }
    if (d.x() < -1e-12) consider(-p.x() / d.x(), false);
    if (d.y() > 1e-12) consider((h - p.y()) / d.y(), false);
    if (d.y() < -1e-12) consider(-p.y() / d.y(), false);
    scan.ranges.push_back(through_door ? 30.0f : static_cast<float>(best));
  }
  return scan;
}

Keyframe At(const Pose2& pose, const LaserScan& scan, const Pose2& mount = Pose2()) {
  Keyframe k;
  k.pose = pose;
  k.sensor_in_robot = mount;
  k.scan = scan;
  return k;
}

TEST(GlobalMapTest, ClosedRoomIsMappedWithWallsAndFreeInside) {
  GlobalMap map;
  ASSERT_TRUE(map.Insert(At(Pose2(2.0, 1.5, 0.3), RoomScan(Pose2(2.0, 1.5, 0.3), 6, 4)), 1.0).ok());
  ASSERT_TRUE(
      map.Insert(At(Pose2(4.5, 2.5, -1.0), RoomScan(Pose2(4.5, 2.5, -1.0), 6, 4)), 2.0).ok());
  const Grid2D<uint8_t> grid = map.Encoded();
  const MapLimits& limits = grid.limits();
  auto at = [&](double x, double y) { return grid.at(limits.WorldToCell(Eigen::Vector2d(x, y))); };
  EXPECT_LT(at(3.0, 2.0), 25);            // Inside: free.
  EXPECT_GT(at(6.01, 2.0), 65);           // The wall x = 6.
  EXPECT_GT(at(3.0, 4.01), 65);           // The wall y = 4.
  EXPECT_EQ(at(8.0, 2.0), kUnknownCell);  // Behind the wall.
  // Observed area: the 24 m² room plus the one-cell wall band, give or take.
  EXPECT_NEAR(map.ExploredArea(), 24.0, 2.0);
  EXPECT_LT(map.FreeArea(), map.ExploredArea());  // Walls are observed, not free.
  EXPECT_GT(map.FreeArea(), 18.0);
  EXPECT_TRUE(map.FrontierCentroids().empty());  // Wall bands are not frontiers.
  EXPECT_EQ(map.keyframes(), 2);
}

TEST(GlobalMapTest, OpenDoorwayIsAFrontier) {
  GlobalMap map;
  // Three keyframes: one miss does not make a cell free at the map's thresholds.
  for (double x : {1.8, 2.0, 2.2}) {
    const Pose2 pose(x, 2.0, 0.0);
    ASSERT_TRUE(map.Insert(At(pose, RoomScan(pose, 6, 4, 1.5, 2.5)), 1.0).ok());
  }
  const std::vector<Eigen::Vector2d> frontiers = map.FrontierCentroids();
  ASSERT_FALSE(frontiers.empty());
  bool near_door = false;
  for (const Eigen::Vector2d& f : frontiers) {
    // The doorway's beams clear 8 m; their frontier lies beyond the wall line.
    near_door |= f.x() > 6.0 && std::abs(f.y() - 2.0) < 2.5;
  }
  EXPECT_TRUE(near_door);
}

// Wall cells (>= 65 %) of the corridor [0, 24] x [0, 2] mapped from one scan
// in its middle: most beams meet the walls at a grazing angle.
int CorridorWallCells(const GlobalMapOptions& options) {
  GlobalMap map(options);
  const Pose2 pose(12.0, 1.0, 0.0);
  EXPECT_TRUE(map.Insert(At(pose, RoomScan(pose, 24, 2)), 1.0).ok());
  const Grid2D<uint8_t> grid = map.Encoded();
  int walls = 0;
  for (int i = 0; i < grid.width(); ++i) {
    for (double y : {-0.025, 0.025, 1.975, 2.025}) {  // Hits land on either side of y = 0, 2.
      const CellIndex c(i, grid.limits().WorldToCell({0.0, y}).y());
      const uint8_t v = grid.at(c);
      walls += v != kUnknownCell && v >= 65 ? 1 : 0;
    }
  }
  return walls;
}

TEST(GlobalMapTest, InsertsWithTheRobotsGrazingRule) {
  // The station's map before it shared the robots' rules: hit_free_gap only.
  GlobalMapOptions without;
  without.insertion.grazing_free_cells = 0.0;
  const int eroded = CorridorWallCells(without);
  const int kept = CorridorWallCells(GlobalMapOptions{});
  EXPECT_GT(kept, eroded);
}

TEST(GlobalMapTest, VersionsFollowOneSequenceAndTilesSinceCatchesUp) {
  GlobalMap map;
  EXPECT_TRUE(map.TakeChanged().empty());
  ASSERT_TRUE(map.Insert(At(Pose2(2, 1.5, 0), RoomScan(Pose2(2, 1.5, 0), 6, 4)), 1.0).ok());
  const std::vector<VersionedTile> first = map.TakeChanged();
  ASSERT_FALSE(first.empty());
  std::set<uint64_t> versions;
  for (const VersionedTile& v : first) versions.insert(v.tile.version);
  EXPECT_EQ(versions.size(), first.size());
  EXPECT_EQ(*versions.rbegin(), map.version());
  EXPECT_TRUE(map.TakeChanged().empty());  // Nothing new.
  const uint64_t seen = map.version();

  // The same view again changes log-odds, rarely percents; a new view does.
  ASSERT_TRUE(map.Insert(At(Pose2(5, 3, 2), RoomScan(Pose2(5, 3, 2), 6, 4)), 2.0).ok());
  const std::vector<VersionedTile> second = map.TakeChanged();
  ASSERT_FALSE(second.empty());
  for (const VersionedTile& v : second) {
    EXPECT_GT(v.tile.version, seen);
    EXPECT_DOUBLE_EQ(v.t, 2.0);
  }
  const std::vector<VersionedTile> since = map.TilesSince(seen);
  EXPECT_EQ(since.size(), second.size());
  std::set<std::pair<int, int>> keys;
  for (const auto& v : first) keys.insert({v.tile.key.tx, v.tile.key.ty});
  for (const auto& v : second) keys.insert({v.tile.key.tx, v.tile.key.ty});
  EXPECT_EQ(map.TilesSince(0).size(), keys.size());
  // Tiles carry the map's cells.
  Grid2D<uint8_t> rebuilt(map.Encoded().limits(), kUnknownCell);
  for (const VersionedTile& v : map.TilesSince(0)) MergeTile(v.tile, TileMerge::kReplace, &rebuilt);
  EXPECT_EQ(rebuilt.data(), map.Encoded().data());
}

TEST(GlobalMapTest, ResumedVersionsStayAboveStoredOnes) {
  GlobalMap map;
  map.ResumeVersionsAbove(1000);
  ASSERT_TRUE(map.Insert(At(Pose2(2, 1.5, 0), RoomScan(Pose2(2, 1.5, 0), 6, 4)), 1.0).ok());
  for (const VersionedTile& v : map.TakeChanged()) EXPECT_GT(v.tile.version, 1000u);
}

TEST(GlobalMapTest, ScansAreSeenFromEachKeyframesLidarMount) {
  // A LIDAR 0.3 m ahead of the robot centre, turned by 0.5 rad: the same map
  // as a keyframe whose pose is the sensor's.
  const Pose2 robot(2.0, 1.5, 0.2), mount(0.3, 0.0, 0.5);
  const LaserScan scan = RoomScan(robot * mount, 6, 4);
  GlobalMap mounted, at_sensor;
  ASSERT_TRUE(mounted.Insert(At(robot, scan, mount), 1.0).ok());
  ASSERT_TRUE(at_sensor.Insert(At(robot * mount, scan), 1.0).ok());
  EXPECT_EQ(mounted.Encoded().data(), at_sensor.Encoded().data());
  Keyframe bad = At(robot, scan, Pose2(NAN, 0.0, 0.0));
  EXPECT_EQ(mounted.Insert(bad, 2.0).code(), StatusCode::kInvalidArgument);
}

TEST(GlobalMapTest, RefusesMalformedKeyframes) {
  GlobalMap map;
  LaserScan empty;
  EXPECT_EQ(map.Insert(At(Pose2(), empty), 0).code(), StatusCode::kInvalidArgument);
  LaserScan scan = RoomScan(Pose2(1, 1, 0), 6, 4);
  LaserScan flat = scan;
  flat.angle_increment = 0;
  EXPECT_EQ(map.Insert(At(Pose2(1, 1, 0), flat), 0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(map.Insert(At(Pose2(NAN, 1, 0), scan), 0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(map.Insert(At(Pose2(1e7, 1, 0), scan), 0).code(), StatusCode::kInvalidArgument);
  LaserScan huge = scan;
  huge.ranges.assign(10000, 1.0f);
  EXPECT_EQ(map.Insert(At(Pose2(1, 1, 0), huge), 0).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(map.empty());
  // NaN ranges are skipped, not inserted.
  LaserScan nan_ranges = scan;
  nan_ranges.ranges[3] = NAN;
  EXPECT_TRUE(map.Insert(At(Pose2(1, 1, 0), nan_ranges), 0).ok());
}

// Issue 18 §2: a keyframe 1 km (or 1.5 km) from the start passed the 10 km
// sanity limit and grew the grid to 20k x 20k cells (5.2 GB, 15 s; at 1.5 km
// an out-of-memory abort). The cell cap refuses it, whatever the extent.
TEST(GlobalMapTest, AFarKeyframeDoesNotGrowTheMap) {
  GlobalMap map;
  const Pose2 home(2.0, 1.5, 0.0);
  ASSERT_TRUE(map.Insert(At(home, RoomScan(home, 6, 4)), 1.0).ok());
  const Grid2D<uint8_t> before = map.Encoded();
  for (double far : {1000.0, 1500.0}) {
    const Pose2 away(far, 1.5, 0.0);
    const Status s = map.Insert(At(away, RoomScan(Pose2(2.0, 1.5, 0.0), 6, 4)), 2.0);
    EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << far;
    EXPECT_NE(s.message().find("over the cap"), std::string::npos) << s.message();
  }
  const Grid2D<uint8_t> after = map.Encoded();
  EXPECT_EQ(after.limits().width(), before.limits().width());
  EXPECT_EQ(after.limits().height(), before.limits().height());
  EXPECT_EQ(map.keyframes(), 1);
  // Within the cap the map still grows as robots explore (100 m away: fine).
  const Pose2 hall(100.0, 1.5, 0.0);
  EXPECT_TRUE(map.Insert(At(hall, RoomScan(Pose2(2.0, 1.5, 0.0), 6, 4)), 3.0).ok());
}

TEST(GlobalMapTest, KeyframesOutsideTheMissionsAreaAreRefused) {
  GlobalMapOptions options;
  options.extent = MapExtent{Eigen::Vector2d(-5, -5), Eigen::Vector2d(20, 15)};
  GlobalMap map(options);
  const Pose2 inside(2.0, 1.5, 0.0);
  ASSERT_TRUE(map.Insert(At(inside, RoomScan(inside, 6, 4)), 1.0).ok());
  const Pose2 outside(25.0, 1.5, 0.0);
  const Status s = map.Insert(At(outside, RoomScan(inside, 6, 4)), 2.0);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_NE(s.message().find("outside the mission's area"), std::string::npos) << s.message();
  // A small cap refuses a scan that would need more cells than it allows.
  GlobalMapOptions tight;
  tight.max_cells = 64 * 64;
  GlobalMap small(tight);
  EXPECT_EQ(small.Insert(At(inside, RoomScan(inside, 6, 4)), 1.0).code(), StatusCode::kOutOfRange);
  EXPECT_TRUE(small.empty());
}

TEST(GlobalMapTest, ReplaceVersionsOnlyTheTilesThatChanged) {
  const Pose2 a(2.0, 1.5, 0.3), b(14.0, 2.0, 0.0);
  auto build = [&](const Pose2& second) {
    GlobalMap m;
    EXPECT_TRUE(m.Insert(At(a, RoomScan(a, 6, 4)), 1.0).ok());
    EXPECT_TRUE(
        m.Insert(At(second, RoomScan(Pose2(second.x() - 10.0, second.y(), second.theta()), 6, 4)),
                 2.0)
            .ok());
    return m;
  };
  GlobalMap live = build(b);
  const std::vector<VersionedTile> first = live.TakeChanged();
  ASSERT_FALSE(first.empty());
  const uint64_t v0 = live.version();

  // The same keyframes at the same poses: nothing to send.
  live.Replace(build(b));
  EXPECT_TRUE(live.TakeChanged().empty());
  EXPECT_EQ(live.version(), v0);

  // The second keyframe moved by 0.3 m: only its room's tiles change.
  live.Replace(build(Pose2(14.3, 2.0, 0.0)));
  const std::vector<VersionedTile> moved = live.TakeChanged();
  ASSERT_FALSE(moved.empty());
  EXPECT_LT(moved.size(), first.size());
  for (const VersionedTile& v : moved) {
    EXPECT_GT(v.tile.version, v0);
    EXPECT_GT(v.tile.key.tx * kTileSize * 0.05, 6.0);  // Not the first room's tiles.
  }
  EXPECT_EQ(live.TilesSince(v0).size(), moved.size());

  // An empty rebuild: every tile handed out comes back unknown.
  live.Replace(GlobalMap());
  const std::vector<VersionedTile> cleared = live.TakeChanged();
  EXPECT_EQ(cleared.size(), live.TilesSince(0).size());
  for (const VersionedTile& v : cleared) {
    for (uint8_t c : v.tile.cells) ASSERT_EQ(c, kUnknownCell);
  }
}

}  // namespace
}  // namespace cartomatic::mapping
