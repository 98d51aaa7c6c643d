#include "robot/node/fleet_map.h"

#include <gmock/gmock.h>

#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using testing::IsOk;

MapTile Tile(int tx, int ty, uint64_t version, uint8_t fill, double resolution = 0.1) {
  MapTile t;
  t.key = TileKey{tx, ty};
  t.level = 1;
  t.version = version;
  t.resolution = resolution;
  t.cells.fill(fill);
  return t;
}

TEST(FleetMapTest, EmptyMergesToEmptyGrid) {
  FleetMap map(0, 0.1);
  EXPECT_EQ(map.Merge().limits().num_cells(), 0);
}

TEST(FleetMapTest, MergeCoversEveryTileInTheMissionFrame) {
  FleetMap map(0, 0.1);
  ASSERT_THAT(map.Update(0, Tile(0, 0, 1, 10)), IsOk());
  ASSERT_THAT(map.Update(2, Tile(-1, 1, 1, 90)), IsOk());
  const Grid2D<uint8_t> merged = map.Merge();
  EXPECT_EQ(merged.width(), 2 * kTileSize);
  EXPECT_EQ(merged.height(), 2 * kTileSize);
  EXPECT_NEAR(merged.limits().origin().x(), -6.4, 1e-9);
  EXPECT_NEAR(merged.limits().origin().y(), 0.0, 1e-9);
  EXPECT_EQ(merged.at(merged.limits().WorldToCell({0.05, 0.05})), 10);
  EXPECT_EQ(merged.at(merged.limits().WorldToCell({-0.05, 6.45})), 90);
  EXPECT_EQ(merged.at(merged.limits().WorldToCell({-0.05, 0.05})), kUnknownCell);
}

TEST(FleetMapTest, OwnCellsWinPeersMergeByHighestOccupancy) {
  FleetMap map(1, 0.1);
  MapTile own = Tile(0, 0, 1, kUnknownCell);
  own.cells[0] = 5;  // Own: free at cell 0.
  ASSERT_THAT(map.Update(1, own), IsOk());
  MapTile a = Tile(0, 0, 1, 20);
  a.cells[1] = kUnknownCell;
  MapTile b = Tile(0, 0, 1, 80);
  b.cells[2] = 10;
  ASSERT_THAT(map.Update(0, a), IsOk());
  ASSERT_THAT(map.Update(2, b), IsOk());
  const Grid2D<uint8_t> merged = map.Merge();
  EXPECT_EQ(merged.at(0, 0), 5);   // Own map wins although both peers say more.
  EXPECT_EQ(merged.at(1, 0), 80);  // Only b knows it.
  EXPECT_EQ(merged.at(2, 0), 20);  // Highest of 20 and 10.
  EXPECT_EQ(merged.at(3, 0), 80);  // Highest of 20 and 80: a thin wall survives.
}

TEST(FleetMapTest, StaleVersionsAreIgnored) {
  FleetMap map(0, 0.1);
  ASSERT_THAT(map.Update(3, Tile(0, 0, 5, 40)), IsOk());
  ASSERT_THAT(map.Update(3, Tile(0, 0, 4, 90)), IsOk());  // Redelivered older sample.
  EXPECT_EQ(map.Merge().at(0, 0), 40);
  ASSERT_THAT(map.Update(3, Tile(0, 0, 6, 90)), IsOk());
  EXPECT_EQ(map.Merge().at(0, 0), 90);
  EXPECT_EQ(map.TileCount(3), 1);
}

TEST(FleetMapTest, AcceptsTheResolutionAsItTravelsOnTheWire) {
  FleetMap map(0, 0.1);
  // MapTile.resolution is a float on DDS: 0.1f is 0.100000001490116.
  ASSERT_THAT(map.Update(2, Tile(0, 0, 1, 40, static_cast<double>(0.1f))), IsOk());
  EXPECT_EQ(map.TileCount(2), 1);
}

TEST(FleetMapTest, RejectsAnotherResolution) {
  FleetMap map(0, 0.1);
  const Status s = map.Update(4, Tile(0, 0, 1, 40, 0.05));
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), ::testing::HasSubstr("robot 4"));
  EXPECT_EQ(map.TileCount(4), 0);
}

TEST(ExtractLevelTilesTest, SubSamplesChangedTilesAndKeepsThinWalls) {
  OccupancyGrid grid = OccupancyGrid::Covering(0.05, {-1.0, -1.0}, {1.0, 1.0});
  // Free cells along y = 0.025 ending in a wall cell at x = 0.525.
  const MapLimits& l = grid.limits();
  for (int k = 0; k < 3; ++k) {
    for (double x = 0.025; x < 0.5; x += 0.05) grid.ApplyMiss(l.WorldToCell({x, 0.025}));
    grid.ApplyHit(l.WorldToCell({0.525, 0.025}));
  }
  std::vector<TileKey> dirty = grid.tiles().TakeDirty();
  ASSERT_FALSE(dirty.empty());
  const std::vector<MapTile> tiles = ExtractLevelTiles(grid, dirty, 1);
  ASSERT_EQ(tiles.size(), 1u);
  const MapTile& t = tiles[0];
  EXPECT_EQ(t.level, 1);
  EXPECT_NEAR(t.resolution, 0.1, 1e-12);
  EXPECT_EQ(t.key.tx, 0);
  EXPECT_EQ(t.key.ty, 0);
  EXPECT_GE(t.version, 1u);
  // Coarse cell (5, 0) covers x in [0.5, 0.6): the wall.
  EXPECT_GT(t.cells[5], 80);
  EXPECT_LT(t.cells[2], 50);
  EXPECT_EQ(t.cells[kTileSize * 10], kUnknownCell);

  // A second change bumps the coarse version.
  grid.ApplyHit(l.WorldToCell({0.025, 0.525}));
  const std::vector<MapTile> again = ExtractLevelTiles(grid, grid.tiles().TakeDirty(), 1);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_GT(again[0].version, t.version);
}

}  // namespace
}  // namespace cartomatic::node
