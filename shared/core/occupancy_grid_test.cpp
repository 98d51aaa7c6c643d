#include "shared/core/occupancy_grid.h"

#include <gmock/gmock.h>

namespace cartomatic {
namespace {

OccupancyGrid MakeGrid() { return OccupancyGrid(MapLimits(0.1, Eigen::Vector2d::Zero(), 128, 64)); }

TEST(OccupancyGridTest, StartsUnknown) {
  const OccupancyGrid g = MakeGrid();
  EXPECT_TRUE(g.IsUnknown(CellIndex(5, 5)));
  EXPECT_FALSE(g.IsFree(CellIndex(5, 5)));
  EXPECT_FALSE(g.IsObstacle(CellIndex(5, 5)));
  EXPECT_TRUE(g.IsUnknown(CellIndex(-1, 5)));  // Outside: unknown, not an obstacle.
}

TEST(OccupancyGridTest, ObstacleAboveHalfOfMaximum) {
  OccupancyGrid g = MakeGrid();
  const CellIndex c(10, 10);
  // One hit (0.85 log-odds) stays below half of max (1.75): known, counted free.
  EXPECT_EQ(g.ApplyHit(c), ObstacleFlip::kNone);
  EXPECT_EQ(g.State(c), CellState::kFree);
  EXPECT_EQ(g.ApplyHit(c), ObstacleFlip::kNone);
  // The third passes it: the update says so once.
  EXPECT_EQ(g.ApplyHit(c), ObstacleFlip::kBecameObstacle);
  EXPECT_EQ(g.State(c), CellState::kOccupied);
  EXPECT_EQ(g.ApplyHit(c), ObstacleFlip::kNone);
}

TEST(OccupancyGridTest, ClampsSoEvidenceCanBeOverturned) {
  OccupancyGrid g = MakeGrid();
  const CellIndex c(3, 3);
  for (int k = 0; k < 100; ++k) g.ApplyHit(c);
  EXPECT_NEAR(g.LogOdds(c), g.options().max_log_odds, 1e-6);
  int misses = 0;
  ObstacleFlip flip = ObstacleFlip::kNone;
  while (g.State(c) == CellState::kOccupied) {
    flip = g.ApplyMiss(c);
    ++misses;
  }
  // From max 3.5 down past 1.75 at 0.405 per miss: 5 misses, not 100.
  EXPECT_EQ(misses, 5);
  EXPECT_EQ(flip, ObstacleFlip::kStoppedBeingObstacle);
  for (int k = 0; k < 100; ++k) g.ApplyMiss(c);
  EXPECT_NEAR(g.LogOdds(c), g.options().min_log_odds, 1e-6);
}

TEST(OccupancyGridTest, MarksChangedTilesOnce) {
  OccupancyGrid g = MakeGrid();
  for (int i = 5; i < 100; ++i) g.ApplyMiss(CellIndex(i, 5));  // Tiles (0,0) and (1,0).
  auto dirty = g.tiles().TakeDirty();
  EXPECT_EQ(dirty.size(), 2u);
  EXPECT_EQ(g.tiles().version(TileKey{0, 0}), 1u);
  EXPECT_TRUE(g.tiles().TakeDirty().empty());
  g.ApplyHit(CellIndex(1, 1));
  dirty = g.tiles().TakeDirty();
  ASSERT_EQ(dirty.size(), 1u);
  EXPECT_EQ(g.tiles().version(TileKey{0, 0}), 2u);
}

TEST(OccupancyGridTest, GrowsInWholeTilesKeepingContentAndTileKeys) {
  OccupancyGrid g = MakeGrid();
  const Eigen::Vector2d wall(3.05, 2.05);
  for (int k = 0; k < 3; ++k) {
    for (int i = 10; i < 30; ++i) g.ApplyMiss(CellIndex(i, 20));
    g.ApplyHit(g.limits().WorldToCell(wall));
  }
  (void)g.tiles().TakeDirty();
  const MapLimits before = g.limits();
  EXPECT_FALSE(g.GrowToInclude({5.0, 5.0}, 0.5));
  EXPECT_TRUE(g.GrowToInclude({-3.0, -1.0}, 0.5));
  EXPECT_LT(g.limits().origin().x(), -3.4);
  EXPECT_EQ(g.limits().width() % kTileSize, 0);
  EXPECT_NEAR(std::fmod(-g.limits().origin().x(), 0.1 * kTileSize), 0.0, 1e-9);
  EXPECT_GT(g.limits().num_cells(), before.num_cells());
  EXPECT_TRUE(g.IsObstacle(g.limits().WorldToCell(wall)));
  EXPECT_TRUE(g.IsFree(g.limits().WorldToCell({2.0, 2.05})));
  // A cell that was in tile (0, 0) before growing is still in global tile (0, 0).
  g.ApplyMiss(g.limits().WorldToCell({0.15, 0.15}));
  const auto dirty = g.tiles().TakeDirty();
  ASSERT_EQ(dirty.size(), 1u);
  EXPECT_EQ(dirty[0], (TileKey{0, 0}));
}

TEST(OccupancyGridTest, EncodeUsesPercentAndUnknown) {
  OccupancyGrid g = MakeGrid();
  g.ApplyMiss(CellIndex(1, 1));
  for (int k = 0; k < 10; ++k) g.ApplyHit(CellIndex(2, 1));
  const Grid2D<uint8_t> e = g.Encode();
  EXPECT_EQ(e.at(0, 0), kUnknownCell);
  EXPECT_EQ(e.at(1, 1), 40);
  EXPECT_EQ(e.at(2, 1), 97);
  const Grid2D<uint8_t> mask = g.ObstacleMask();
  EXPECT_EQ(mask.at(2, 1), 1);
  EXPECT_EQ(mask.at(1, 1), 0);
  const Grid2D<uint8_t> free = g.FreeMask();
  EXPECT_EQ(free.at(1, 1), 1);
  EXPECT_EQ(free.at(2, 1), 0);
  EXPECT_EQ(free.at(0, 0), 0);  // Unknown is not free.
}

}  // namespace
}  // namespace cartomatic
