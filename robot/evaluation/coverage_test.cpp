#include "robot/evaluation/coverage.h"

#include <gmock/gmock.h>

#include <numeric>
#include <random>

#include "shared/core/map_tiles.h"

namespace cartomatic::evaluation {
namespace {

constexpr uint8_t kFree = 0;
constexpr uint8_t kWall = 100;
constexpr double kRadius = 0.15;  // 1.5 cells at 0.1 m.

// Fills [i0, i1) x [j0, j1).
void Fill(Grid2D<uint8_t>* g, int i0, int j0, int i1, int j1, uint8_t v) {
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) g->at(i, j) = v;
}

int64_t Count(const Grid2D<uint8_t>& mask) {
  return std::accumulate(mask.data().begin(), mask.data().end(), int64_t{0});
}

// Room W [5, 25) x [5, 25) at 0.1 m, walls one cell thick. East of it room
// E [26, 46) through a 6-cell door (fits the 0.3 m robot), north of W a
// closet [5, 25) x [26, 30) through a 2-cell gap (does not), and a sealed
// room [30, 45) x [30, 40).
Grid2D<uint8_t> Plan() {
  Grid2D<uint8_t> g(MapLimits(0.1, Eigen::Vector2d::Zero(), 50, 45), kUnknownCell);
  Fill(&g, 4, 4, 47, 31, kWall);
  Fill(&g, 5, 5, 25, 25, kFree);
  Fill(&g, 26, 5, 46, 25, kFree);
  Fill(&g, 25, 12, 26, 18, kFree);  // Door W-E.
  Fill(&g, 5, 26, 25, 30, kFree);
  Fill(&g, 14, 25, 16, 26, kFree);  // Gap W-closet.
  Fill(&g, 29, 29, 46, 41, kWall);
  Fill(&g, 30, 30, 45, 40, kFree);
  return g;
}

const std::vector<CellIndex> kStart = {CellIndex(10, 10)};

TEST(ReachableAreaTest, CountsTheRoomsTheFootprintReachesUpToTheirWalls) {
  const Grid2D<uint8_t> area = ReachableArea(Plan(), kStart, kRadius);
  // Both rooms whole (corners included: the corner cell is sqrt2 < 1.5 cells
  // from the nearest centre) and the door; not the closet, the gap or the
  // sealed room.
  EXPECT_EQ(Count(area), 400 + 400 + 6);
  EXPECT_TRUE(area.at(5, 5));
  EXPECT_TRUE(area.at(45, 24));
  EXPECT_FALSE(area.at(10, 27));
  EXPECT_FALSE(area.at(14, 25));
  EXPECT_FALSE(area.at(35, 35));
  EXPECT_FALSE(area.at(4, 10));  // Walls are never part of it.
}

TEST(ReachableAreaTest, StartInsideTheInflationOrAWallReachesNothing) {
  const std::vector<CellIndex> near_wall = {CellIndex(5, 10)};
  EXPECT_EQ(Count(ReachableArea(Plan(), near_wall, kRadius)), 0);
  const std::vector<CellIndex> in_wall = {CellIndex(4, 10)};
  EXPECT_EQ(Count(ReachableArea(Plan(), in_wall, kRadius)), 0);
}

TEST(ReachableAreaTest, GridBorderCountsAsWall) {
  Grid2D<uint8_t> open(MapLimits(0.1, Eigen::Vector2d::Zero(), 10, 10), kFree);
  const std::vector<CellIndex> start = {CellIndex(5, 5)};
  // Centres need 2 cells to the outside (1.5 cells radius), i.e. i in [1, 8];
  // the sweep covers every cell.
  EXPECT_EQ(Count(ReachableArea(open, start, kRadius)), 100);
  // Radius 4.5 cells: centres [4, 5]^2; the sweep misses 3 cells in each corner.
  EXPECT_EQ(Count(ReachableArea(open, start, 0.45)), 88);
}

// The reachable room W only.
Grid2D<uint8_t> RoomW() {
  Grid2D<uint8_t> mask(MapLimits(0.1, Eigen::Vector2d::Zero(), 50, 45), 0);
  Fill(&mask, 5, 5, 25, 25, 1);  // x, y in [0.5, 2.5).
  return mask;
}

TEST(CoverageTest, ComparesThroughWorldCoordinatesAcrossResolutionsAndOrigins) {
  const Grid2D<uint8_t> reachable = RoomW();
  // 0.5 m cells from x = 0.3: column k spans [0.3 + 0.5k, 0.8 + 0.5k). Known
  // from column 2 on, i.e. x >= 1.3: reachable centres 1.35 .. 2.45 (i 13..24).
  Grid2D<uint8_t> map(MapLimits(0.5, Eigen::Vector2d(0.3, -0.2), 10, 10), kUnknownCell);
  for (int j = 0; j < 10; ++j)
    for (int i = 2; i < 10; ++i) map.at(i, j) = (i + j) % 2 ? kFree : kWall;  // Any known value.
  const CoverageCount c = CountCoverage(reachable, map);
  EXPECT_EQ(c.reachable, 400);
  EXPECT_EQ(c.known, 12 * 20);
  EXPECT_DOUBLE_EQ(Coverage(reachable, map), 0.6);
}

TEST(CoverageTest, OutsideTheMapIsUnknownAndAnEmptyMaskIsZero) {
  const Grid2D<uint8_t> reachable = RoomW();
  // Known everywhere, but the map ends at y = 1.5 (reachable rows 5..14).
  const Grid2D<uint8_t> map(MapLimits(0.05, Eigen::Vector2d::Zero(), 100, 30), kFree);
  EXPECT_DOUBLE_EQ(Coverage(reachable, map), 0.5);
  const Grid2D<uint8_t> empty(reachable.limits(), 0);
  EXPECT_EQ(Coverage(empty, map), 0.0);
}

TEST(CoverageTest, WeightsOfKnownCellsSumToTheKnownCount) {
  const Grid2D<uint8_t> reachable = ReachableArea(Plan(), kStart, kRadius);
  const MapLimits limits(0.13, Eigen::Vector2d(0.21, -0.4), 40, 40);
  Grid2D<uint8_t> map(limits, kUnknownCell);
  std::mt19937 rng(3);
  for (uint8_t& v : map.data()) v = rng() % 3 == 0 ? kUnknownCell : kFree;
  const Grid2D<int32_t> weights = CoverageWeights(reachable, limits);
  int64_t known = 0, total = 0;
  for (size_t k = 0; k < weights.data().size(); ++k) {
    total += weights.data()[k];
    if (map.data()[k] != kUnknownCell) known += weights.data()[k];
  }
  const CoverageCount c = CountCoverage(reachable, map);
  EXPECT_EQ(known, c.known);
  EXPECT_EQ(total, c.reachable);  // The map covers the whole plan.
  EXPECT_GT(c.known, 0);
  EXPECT_LT(c.known, c.reachable);
}

}  // namespace
}  // namespace cartomatic::evaluation
