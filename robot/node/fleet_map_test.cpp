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

}  // namespace
}  // namespace cartomatic::node
