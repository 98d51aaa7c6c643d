#include "shared/mapping/grid_tiles.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>

#include "shared/mapping/scan_insertion.h"

namespace cartomatic::mapping {
namespace {

// A room [0, 6] x [0, 4] seen from two poses, with a thin wall at x = 3 (a
// partition from y = 0 to 1.5): about 2.5 tiles of 0.05 m in each direction,
// origin at global cell (-128, -64).
OccupancyGrid MappedRoom() {
  OccupancyGrid grid = OccupancyGrid::Covering(0.05, {-5.0, -2.0}, {8.0, 5.0});
  for (const Pose2& pose : {Pose2(1.5, 2.0, 0.0), Pose2(4.5, 2.5, 1.0)}) {
    LaserScan scan;
    scan.angle_min = -std::numbers::pi;
    scan.angle_increment = std::numbers::pi / 360;
    scan.range_min = 0.1;
    scan.range_max = 30.0;
    for (int k = 0; k < 720; ++k) {
      const double a = pose.theta() + scan.BeamAngle(k);
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      double t = 1e9;
      const Eigen::Vector2d p = pose.translation();
      if (d.x() > 1e-12) t = std::min(t, (6.0 - p.x()) / d.x());
      if (d.x() < -1e-12) t = std::min(t, -p.x() / d.x());
      if (d.y() > 1e-12) t = std::min(t, (4.0 - p.y()) / d.y());
      if (d.y() < -1e-12) t = std::min(t, -p.y() / d.y());
      if (std::abs(d.x()) > 1e-12) {  // The partition.
        const double tp = (3.0 - p.x()) / d.x();
        if (tp > 0 && tp < t && p.y() + tp * d.y() < 1.5) t = tp;
      }
      scan.ranges.push_back(static_cast<float>(t));
    }
    for (int k = 0; k < 3; ++k) InsertScan(pose, scan, ScanInsertionOptions{}, &grid);
  }
  return grid;
}

std::vector<TileKey> AllTiles(const OccupancyGrid& grid) {
  const CellIndex offset = GlobalCellOffset(grid.limits());
  std::vector<TileKey> keys;
  for (int ty = 0; ty < grid.limits().height() / kTileSize; ++ty) {
    for (int tx = 0; tx < grid.limits().width() / kTileSize; ++tx) {
      keys.push_back(TileKey{offset.x() / kTileSize + tx, offset.y() / kTileSize + ty});
    }
  }
  return keys;
}

TEST(GridTilesTest, LevelZeroTilesMosaicBackToTheEncodedGrid) {
  const OccupancyGrid grid = MappedRoom();
  std::vector<MapTile> tiles;
  for (const TileKey& key : AllTiles(grid)) tiles.push_back(ExtractTileAtLevel(grid, key, 0));
  const Grid2D<uint8_t> mosaic = MosaicTiles(tiles, 0.05);
  EXPECT_EQ(mosaic.limits(), grid.limits());
  EXPECT_EQ(mosaic.data(), grid.Encode().data());
}

TEST(GridTilesTest, LevelOneTilesMosaicToTheSubSampledGrid) {
  OccupancyGrid grid = MappedRoom();
  const std::vector<TileKey> changed = grid.tiles().TakeDirty();
  const std::vector<MapTile> tiles = ExtractChangedTilesAtLevel(grid, changed, 1);
  ASSERT_FALSE(tiles.empty());
  for (const MapTile& t : tiles) {
    EXPECT_EQ(t.level, 1);
    EXPECT_DOUBLE_EQ(t.resolution, 0.1);
  }
  const Grid2D<uint8_t> mosaic = MosaicTiles(tiles, 0.1);
  const Grid2D<uint8_t> expected = SubSample(grid.Encode(), 2);
  // Cell by cell through world coordinates: the mosaic covers whole level-1
  // tiles, the sub-sampled grid the level-0 grid.
  int known = 0;
  for (int j = 0; j < mosaic.height(); ++j) {
    for (int i = 0; i < mosaic.width(); ++i) {
      const CellIndex e =
          expected.limits().WorldToCell(mosaic.limits().CellCenter(CellIndex(i, j)));
      ASSERT_EQ(mosaic.at(i, j), expected.ValueOr(e, kUnknownCell)) << i << ", " << j;
      known += mosaic.at(i, j) != kUnknownCell ? 1 : 0;
    }
  }
  EXPECT_GT(known, 2000);  // The 24 m² room at 0.1 m.
  // The thin partition (hits at x = 3 m, in either coarse cell) survives sub-sampling.
  auto occupancy = [&](double x) {
    const uint8_t v = mosaic.at(mosaic.limits().WorldToCell({x, 0.75}));
    return v == kUnknownCell ? 0 : int{v};
  };
  EXPECT_GT(std::max(occupancy(2.95), occupancy(3.05)), 65);
}

TEST(GridTilesTest, ChangedTilesAtALevelCarryTheSumOfTheirVersions) {
  // Level-0 tiles x -1..1, y -1..0.
  OccupancyGrid grid = OccupancyGrid::Covering(0.05, {-1.0, -1.0}, {5.0, 1.0});
  const CellIndex offset = GlobalCellOffset(grid.limits());
  auto local = [&](int gx, int gy) -> CellIndex { return CellIndex(gx, gy) - offset; };
  // Changes in level-0 tiles (0, 0) and (1, 0): both in level-1 tile (0, 0).
  grid.ApplyHit(local(25, 25));
  grid.ApplyMiss(local(24, 25));
  grid.ApplyHit(local(25 + kTileSize, 25));
  std::vector<TileKey> dirty = grid.tiles().TakeDirty();
  ASSERT_EQ(dirty.size(), 2u);
  std::vector<MapTile> tiles = ExtractChangedTilesAtLevel(grid, dirty, 1);
  ASSERT_EQ(tiles.size(), 1u);
  EXPECT_EQ(tiles[0].key, (TileKey{0, 0}));
  EXPECT_EQ(tiles[0].version, 2u);  // 1 + 1.
  // Coarse cell (12, 12) covers fine cells 24..25: the highest occupancy, the hit.
  const int hit = static_cast<int>(std::lround(100.0 * grid.Probability(local(25, 25))));
  EXPECT_EQ(tiles[0].cells[12 * kTileSize + 12], hit);
  EXPECT_EQ(tiles[0].cells[12 * kTileSize + 13], kUnknownCell);
  EXPECT_EQ(tiles[0].cells[12 * kTileSize + 32 + 12], hit);  // Fine (89, 25).
  // Another change of tile (0, 0) bumps the coarse version.
  grid.ApplyHit(local(30, 30));
  dirty = grid.tiles().TakeDirty();
  tiles = ExtractChangedTilesAtLevel(grid, dirty, 1);
  ASSERT_EQ(tiles.size(), 1u);
  EXPECT_EQ(tiles[0].version, 3u);
}

MapTile Tile(int tx, int ty, uint8_t fill) {
  MapTile t;
  t.key = TileKey{tx, ty};
  t.resolution = 0.1;
  t.cells.fill(fill);
  return t;
}

TEST(GridTilesTest, MosaicIsAlignedAsTheGridsItWasCutFrom) {
  EXPECT_EQ(MosaicTiles({}, 0.1).limits().num_cells(), 0);
  // Level-2 tiles (0.2 m) at (2, -1) and (3, 0): a 2 x 2 tile mosaic whose
  // origin is the one OccupancyGrid::Covering gives the same area.
  MapTile a = Tile(2, -1, 30), b = Tile(3, 0, 70);
  a.resolution = b.resolution = 0.2;
  const std::vector<MapTile> tiles = {a, b};
  const Grid2D<uint8_t> m = MosaicTiles(tiles, 0.2);
  const OccupancyGrid grid = OccupancyGrid::Covering(0.2, {25.7, -12.7}, {51.1, 12.7});
  EXPECT_EQ(m.limits(), grid.limits());
  EXPECT_EQ(m.at(m.limits().WorldToCell({25.7, -0.1})), 30);
  EXPECT_EQ(m.at(m.limits().WorldToCell({38.5, 0.1})), 70);
  EXPECT_EQ(m.at(m.limits().WorldToCell({38.5, -0.1})), kUnknownCell);  // Tile (3, -1): none.
}

TEST(GridTilesTest, MergeRulesNeverLetUnknownCellsOverwrite) {
  Grid2D<uint8_t> m(MosaicLimits(std::vector<TileKey>{{0, 0}}, 0.1), kUnknownCell);
  MapTile a = Tile(0, 0, 20);
  a.cells[1] = kUnknownCell;
  MapTile b = Tile(0, 0, 80);
  b.cells[2] = 10;
  MergeTile(a, TileMerge::kMaxOccupancy, &m);
  MergeTile(b, TileMerge::kMaxOccupancy, &m);
  EXPECT_EQ(m.at(1, 0), 80);  // Only b knows it.
  EXPECT_EQ(m.at(2, 0), 20);  // Highest of 20 and 10.
  EXPECT_EQ(m.at(3, 0), 80);  // Highest of 20 and 80: a thin wall survives.
  MapTile own = Tile(0, 0, kUnknownCell);
  own.cells[0] = 5;
  MergeTile(own, TileMerge::kReplace, &m);
  EXPECT_EQ(m.at(0, 0), 5);   // Replaced although both said more.
  EXPECT_EQ(m.at(3, 0), 80);  // Own unknown: kept.
}

TEST(GridTilesTest, SubSampleKeepsThinWallsAndUnknown) {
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
}  // namespace cartomatic::mapping
