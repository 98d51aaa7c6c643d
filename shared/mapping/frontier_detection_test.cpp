#include "shared/mapping/frontier_detection.h"

#include <gmock/gmock.h>

#include "shared/core/map_tiles.h"

namespace cartomatic::mapping {
namespace {

using ::testing::SizeIs;

constexpr double kRes = 0.05;

// The wire map of a room [0, 4) x [0, 3) with one-cell walls around it and a
// doorway y in [1.2, 1.8) in the wall x = 4 (free, seen through); unknown
// beyond the walls. Percentages as the station downloads them.
Grid2D<uint8_t> RoomWithDoorway() {
  Grid2D<uint8_t> g(MapLimits(kRes, Eigen::Vector2d(-1.0, -1.0), 140, 100), kUnknownCell);
  auto cell = [&](double x, double y) { return g.limits().WorldToCell({x, y}); };
  for (double x = -0.025; x < 4.05; x += kRes) {
    for (double y = -0.025; y < 3.05; y += kRes) {
      const bool wall = x < 0 || y < 0 || x > 4.0 || y > 3.0;
      const bool door = x > 4.0 && y > 1.2 && y < 1.8;
      g.at(cell(x, y)) = wall && !door ? 97 : 12;
    }
  }
  return g;
}

TEST(FrontierDetectionTest, ClassifiesAtTheOccupiedThreshold) {
  Grid2D<uint8_t> g(MapLimits(kRes, Eigen::Vector2d::Zero(), 4, 1), kUnknownCell);
  g.at(0, 0) = 25;
  g.at(1, 0) = 26;
  g.at(2, 0) = 100;
  const Grid2D<uint8_t> s = ClassifyCells(g, 26);
  EXPECT_EQ(s.at(0, 0), static_cast<uint8_t>(CellState::kFree));
  EXPECT_EQ(s.at(1, 0), static_cast<uint8_t>(CellState::kOccupied));
  EXPECT_EQ(s.at(2, 0), static_cast<uint8_t>(CellState::kOccupied));
  EXPECT_EQ(s.at(3, 0), static_cast<uint8_t>(CellState::kUnknown));
}

TEST(FrontierDetectionTest, FindsTheDoorwayOfAClosedRoom) {
  const Grid2D<uint8_t> states = ClassifyCells(RoomWithDoorway(), 65);
  // Exploration's thresholds: the whole doorway, 12 cells of the wall column.
  const std::vector<FrontierCluster> f = DetectFrontierClusters(states, {.min_size = 0.3});
  ASSERT_THAT(f, SizeIs(1));
  EXPECT_THAT(f[0].cells, SizeIs(12));
  EXPECT_NEAR(f[0].centroid.x(), 4.025, 1e-9);
  EXPECT_NEAR(f[0].centroid.y(), 1.5, 1e-9);
  // The station's: two cells of clearance from the door posts leave 8 cells.
  const std::vector<FrontierCluster> g =
      DetectFrontierClusters(states, {.min_size = 0.3, .obstacle_clearance_cells = 2});
  ASSERT_THAT(g, SizeIs(1));
  EXPECT_THAT(g[0].cells, SizeIs(8));
  EXPECT_NEAR(g[0].centroid.y(), 1.5, 1e-9);
  // A doorway narrower than min_size is noise.
  EXPECT_THAT(DetectFrontierClusters(states, {.min_size = 0.65}), SizeIs(0));
}

TEST(FrontierDetectionTest, FreeCellsInAWallBandAreNotFrontiersWithClearance) {
  // A grazed wall: its band has free cells next to the unknown behind it.
  Grid2D<uint8_t> g(MapLimits(kRes, Eigen::Vector2d::Zero(), 40, 20), kUnknownCell);
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 10; ++j) g.at(i, j) = 10;  // Free room.
    g.at(i, 10) = (i % 3 == 0) ? 10 : 90;          // The wall band, one free cell in three.
  }
  const Grid2D<uint8_t> states = ClassifyCells(g, 26);
  // With no clearance the band's free cells touch the unknown above (and the
  // room's cells touch the grid's edge, which counts as unknown).
  const std::vector<FrontierCluster> plain = DetectFrontierClusters(states, {.min_size = 0.0});
  const std::vector<FrontierCluster> cleared =
      DetectFrontierClusters(states, {.min_size = 0.0, .obstacle_clearance_cells = 2});
  auto band_cells = [](const std::vector<FrontierCluster>& clusters) {
    int n = 0;
    for (const FrontierCluster& c : clusters)
      for (const CellIndex& cell : c.cells) n += cell.y() == 10 ? 1 : 0;
    return n;
  };
  EXPECT_GT(band_cells(plain), 0);
  EXPECT_EQ(band_cells(cleared), 0);
}

TEST(FrontierDetectionTest, OutsideTheGridCountsAsUnknown) {
  Grid2D<uint8_t> g(MapLimits(kRes, Eigen::Vector2d::Zero(), 20, 20), 10);  // All free.
  const std::vector<FrontierCluster> f =
      DetectFrontierClusters(ClassifyCells(g, 65), {.min_size = 0.3});
  ASSERT_THAT(f, SizeIs(1));  // The border, one 8-connected ring.
  EXPECT_THAT(f[0].cells, SizeIs(4 * 19));
  EXPECT_NEAR(f[0].centroid.x(), 0.5, 1e-9);
  // Scan order: first cell (0, 0), then along the bottom row.
  EXPECT_EQ(f[0].cells[0].x(), 0);
  EXPECT_EQ(f[0].cells[1].x(), 1);
}

}  // namespace
}  // namespace cartomatic::mapping
