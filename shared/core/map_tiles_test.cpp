#include "shared/core/map_tiles.h"

#include <gmock/gmock.h>

namespace cartomatic {
namespace {

TEST(MapTilesTest, TileOfGlobalCellFloorsNegatives) {
  EXPECT_EQ(TileOfGlobalCell(CellIndex(0, 63)), (TileKey{0, 0}));
  EXPECT_EQ(TileOfGlobalCell(CellIndex(64, -1)), (TileKey{1, -1}));
  EXPECT_EQ(TileOfGlobalCell(CellIndex(-64, -65)), (TileKey{-1, -2}));
}

TEST(MapTilesTest, ExtractApplyRoundTrip) {
  // A grid whose origin is at global cell (-64, 0), 100 x 70 cells.
  Grid2D<uint8_t> g(MapLimits(0.05, Eigen::Vector2d(-3.2, 0.0), 100, 70), kUnknownCell);
  for (int j = 0; j < g.height(); ++j)
    for (int i = 0; i < g.width(); ++i) g.at(i, j) = static_cast<uint8_t>((i * 7 + j) % 101);
  Grid2D<uint8_t> copy(g.limits(), kUnknownCell);
  for (int ty = 0; ty <= 1; ++ty)
    for (int tx = -1; tx <= 0; ++tx) {
      const MapTile t = ExtractTile(g, TileKey{tx, ty}, 3);
      EXPECT_EQ(t.version, 3u);
      ApplyTile(t, &copy);
    }
  EXPECT_EQ(copy.data(), g.data());
  // Cells of a tile beyond the grid are unknown.
  const MapTile edge = ExtractTile(g, TileKey{0, 1}, 1);
  EXPECT_EQ(edge.cells[0], g.at(64, 64));
  EXPECT_EQ(edge.cells[63 * kTileSize], kUnknownCell);  // Row 127 > 69.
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

TEST(MapTilesTest, SubSampleKeepsThinWallsAndUnknown) {
  Grid2D<uint8_t> g(MapLimits(0.05, Eigen::Vector2d::Zero(), 8, 8), kUnknownCell);
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 4; ++i) g.at(i, j) = 0;  // Left half free.
  g.at(1, 5) = 100;                              // One wall cell.
  const Grid2D<uint8_t> s = SubSample(g, 4);
  ASSERT_EQ(s.width(), 2);
  EXPECT_DOUBLE_EQ(s.limits().resolution(), 0.2);
  EXPECT_EQ(s.at(0, 0), 0);
  EXPECT_EQ(s.at(0, 1), 100);
  EXPECT_EQ(s.at(1, 0), kUnknownCell);
  // Odd sizes round up.
  EXPECT_EQ(SubSample(Grid2D<uint8_t>(MapLimits(1, Eigen::Vector2d::Zero(), 5, 3), 0), 2).width(),
            3);
}

}  // namespace
}  // namespace cartomatic
