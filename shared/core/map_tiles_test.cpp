#include "shared/core/map_tiles.h"

#include <gmock/gmock.h>

namespace cartomatic {
namespace {

TEST(MapTilesTest, GlobalCellOffsetCountsCellsFromTheMissionOrigin) {
  const CellIndex offset = GlobalCellOffset(MapLimits(0.05, Eigen::Vector2d(-3.2, 6.4), 10, 10));
  EXPECT_EQ(offset.x(), -64);
  EXPECT_EQ(offset.y(), 128);
}

TEST(MapTilesTest, TileOfGlobalCellFloorsNegatives) {
  EXPECT_EQ(TileOfGlobalCell(CellIndex(0, 63)), (TileKey{0, 0}));
  EXPECT_EQ(TileOfGlobalCell(CellIndex(64, -1)), (TileKey{1, -1}));
  EXPECT_EQ(TileOfGlobalCell(CellIndex(-64, -65)), (TileKey{-1, -2}));
}

TEST(MapTilesTest, TrackerBumpsVersionOncePerTake) {
  TileTracker t;
  t.MarkDirty({0, 0});
  t.MarkDirty({0, 0});
  t.MarkDirty({1, 0});
  t.MarkDirty({0, 0});
  EXPECT_EQ(t.TakeDirty().size(), 2u);
  EXPECT_EQ(t.version({0, 0}), 1u);
  EXPECT_EQ(t.version({5, 5}), 0u);
  t.MarkDirty({0, 0});
  EXPECT_EQ(t.TakeDirty().size(), 1u);
  EXPECT_EQ(t.version({0, 0}), 2u);
  EXPECT_EQ(t.version({1, 0}), 1u);
}

}  // namespace
}  // namespace cartomatic
