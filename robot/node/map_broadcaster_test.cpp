#include "robot/node/map_broadcaster.h"

#include <gmock/gmock.h>

#include <algorithm>
#include <set>
#include <utility>

#include "shared/mapping/scan_insertion.h"
#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using ::cartomatic::testing::IsNearly;
using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::IsEmpty;

constexpr int kRobot = 2;
constexpr double kResolution = 0.05;

Time At(double seconds) { return TimeFromSeconds(seconds); }

// 12.8 m x 6.4 m at 5 cm: two tiles at level 1 (6.4 m each), side by side.
OccupancyGrid TwoTileGrid() {
  return OccupancyGrid(MapLimits(kResolution, Eigen::Vector2d::Zero(), 256, 128));
}

// A 1 m beam hitting a wall in the left (x < 6.4 m) or right tile.
void SeeWall(OccupancyGrid& grid, bool right) {
  const double x = right ? 8.0 : 2.0;
  mapping::ScanRays rays;
  rays.origin = rays.lo = Eigen::Vector2d(x, 3.0);
  rays.hi = Eigen::Vector2d(x + 1.0, 3.0);
  rays.rays.push_back({rays.hi, /*hit=*/true});
  mapping::InsertScanRays(rays, {.hit_free_gap = 0.0, .grazing_free_cells = 0.0}, &grid);
}

std::set<std::pair<int, int>> Keys(const std::vector<MapTile>& tiles) {
  std::set<std::pair<int, int>> keys;
  for (const MapTile& t : tiles) keys.insert({t.key.tx, t.key.ty});
  return keys;
}

TEST(MapBroadcasterTest, FirstCallReturnsEveryTileThenChangedOnesEveryTilePeriod) {
  OccupancyGrid grid = TwoTileGrid();
  FleetMap fleet(kRobot, 2 * kResolution);
  MapBroadcaster broadcaster(kRobot, MapBroadcasterOptions{.share_level = 1, .tile_period = 1.0},
                             Pose2(), &grid, &fleet);
  SeeWall(grid, false);
  SeeWall(grid, true);

  const std::vector<MapTile> first = broadcaster.TakeTiles(At(10.0));
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(Keys(first).size(), 2u);
  for (const MapTile& t : first) {
    EXPECT_EQ(t.level, 1);
    EXPECT_DOUBLE_EQ(t.resolution, 2 * kResolution);
  }
  EXPECT_EQ(fleet.TileCount(kRobot), 2);  // The own tiles are in the fleet map too.

  SeeWall(grid, true);
  EXPECT_THAT(broadcaster.TakeTiles(At(10.5)), IsEmpty());  // Not due before 11 s.
  const std::vector<MapTile> second = broadcaster.TakeTiles(At(11.0));
  ASSERT_EQ(second.size(), 1u);  // Only the right tile changed.
  const MapTile& right =
      *std::max_element(first.begin(), first.end(),
                        [](const MapTile& a, const MapTile& b) { return a.key.tx < b.key.tx; });
  EXPECT_EQ(second[0].key.tx, right.key.tx);
  EXPECT_GT(second[0].version, right.version);
  EXPECT_THAT(broadcaster.TakeTiles(At(12.0)), IsEmpty());  // Nothing changed since.
}

TEST(MapBroadcasterTest, SendsTheLatestVersionOfATileOnce) {
  OccupancyGrid grid = TwoTileGrid();
  FleetMap fleet(kRobot, 2 * kResolution);
  MapBroadcaster broadcaster(kRobot, {}, Pose2(), &grid, &fleet);
  SeeWall(grid, false);
  broadcaster.Refresh();  // Before an allocation: the fleet map is current...
  const Grid2D<uint8_t> merged = fleet.Merge();
  EXPECT_NE(merged.at(merged.limits().WorldToCell(Eigen::Vector2d(2.5, 3.0))), kUnknownCell);
  SeeWall(grid, false);
  broadcaster.Refresh();
  const std::vector<MapTile> tiles = broadcaster.TakeTiles(At(1.0));  // ...and both queued.
  ASSERT_EQ(tiles.size(), 1u);
  // The one level-0 tile the wall is in was extracted twice: the newer is sent.
  EXPECT_EQ(tiles[0].version, grid.tiles().version(TileKey{0, 0}));
  EXPECT_EQ(tiles[0].version, 2u);
}

TEST(MapBroadcasterTest, KeyframesAreNumberedStampedAndBounded) {
  OccupancyGrid grid = TwoTileGrid();
  FleetMap fleet(kRobot, 2 * kResolution);
  const Pose2 mount(0.05, 0.0, 0.0);
  MapBroadcaster broadcaster(kRobot, MapBroadcasterOptions{.max_keyframes = 3}, mount, &grid,
                             &fleet);
  for (int k = 0; k < 5; ++k) {
    LaserScan scan;
    scan.stamp = At(1.0 + k);
    scan.ranges = {1.0f, 2.0f};
    broadcaster.AddKeyframe(scan, Pose2(k, 0.0, 0.0));
  }
  // Nobody took them: the oldest two are dropped.
  const std::vector<Keyframe> taken = broadcaster.TakeKeyframes();
  EXPECT_THAT(taken, ElementsAre(Field(&Keyframe::seq, 2u), Field(&Keyframe::seq, 3u),
                                 Field(&Keyframe::seq, 4u)));
  EXPECT_EQ(taken[0].stamp, At(3.0));
  EXPECT_THAT(taken[0].pose, IsNearly(Pose2(2.0, 0.0, 0.0), 1e-12));
  EXPECT_THAT(taken[0].sensor_in_robot, IsNearly(mount, 1e-12));
  EXPECT_EQ(taken[0].scan.ranges, (std::vector<float>{1.0f, 2.0f}));
  EXPECT_THAT(broadcaster.TakeKeyframes(), IsEmpty());
  LaserScan scan;
  scan.stamp = At(9.0);
  broadcaster.AddKeyframe(scan, Pose2());
  EXPECT_THAT(broadcaster.TakeKeyframes(), ElementsAre(Field(&Keyframe::seq, 5u)));
}

TEST(MapBroadcasterTest, RebaseMovesTheNextBroadcastToTheNewClock) {
  OccupancyGrid grid = TwoTileGrid();
  FleetMap fleet(kRobot, 2 * kResolution);
  MapBroadcaster broadcaster(kRobot, {}, Pose2(), &grid, &fleet);
  SeeWall(grid, false);
  EXPECT_EQ(broadcaster.TakeTiles(At(100.0)).size(), 1u);
  broadcaster.RebaseTime(-FromSeconds(99.0));  // The clock restarted: 100 s is now 1 s.
  SeeWall(grid, false);
  EXPECT_THAT(broadcaster.TakeTiles(At(1.5)), IsEmpty());
  EXPECT_EQ(broadcaster.TakeTiles(At(2.0)).size(), 1u);
}

}  // namespace
}  // namespace cartomatic::node
