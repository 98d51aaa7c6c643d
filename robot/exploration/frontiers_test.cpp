#include "robot/exploration/frontiers.h"

#include <gmock/gmock.h>

#include "robot/exploration/test_maps.h"
#include "shared/testing/matchers.h"

namespace cartomatic::exploration {
namespace {

using ::testing::ElementsAre;
using ::testing::SizeIs;
using namespace ::cartomatic::exploration::testing;

// 0.15 m at 0.1 m: a cell one step (or one diagonal) from a wall is blocked,
// two steps away is passable.
const ExplorationMapOptions kMapOptions{.robot_radius = 0.15};

MATCHER_P2(IsCell, i, j, "") { return arg.x() == i && arg.y() == j; }

TEST(ExplorationMapTest, ClassifiesAndInflates) {
  Grid2D<uint8_t> g = UnknownMap(20, 20);
  Room(&g, 2, 2, 12, 12);
  g.at(5, 5) = 64;  // Below occupied_percent: free.
  g.at(6, 6) = 65;  // An obstacle.
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  EXPECT_EQ(map.state.at(0, 0), static_cast<uint8_t>(CellState::kUnknown));
  EXPECT_EQ(map.state.at(1, 1), static_cast<uint8_t>(CellState::kOccupied));
  EXPECT_EQ(map.state.at(5, 5), static_cast<uint8_t>(CellState::kFree));
  EXPECT_EQ(map.state.at(6, 6), static_cast<uint8_t>(CellState::kOccupied));
  EXPECT_EQ(map.passable.at(2, 8), 0);   // 1 cell from the west wall.
  EXPECT_EQ(map.passable.at(3, 10), 1);  // 2 cells from the west wall, 2 from the north.
  EXPECT_EQ(map.passable.at(7, 7), 0);   // Diagonal to the obstacle (1.41 < 1.5 cells).
  EXPECT_EQ(map.passable.at(0, 0), 0);   // Unknown is never passable.
}

TEST(ExplorationMapTest, NearestPassableSnapsARobotOffTheInflation) {
  Grid2D<uint8_t> g = UnknownMap(20, 20);
  Room(&g, 2, 2, 12, 12);
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  EXPECT_THAT(NearestPassable(map.passable, CellIndex(2, 6), 3), ::testing::Optional(IsCell(3, 6)));
  EXPECT_THAT(NearestPassable(map.passable, CellIndex(6, 6), 3), ::testing::Optional(IsCell(6, 6)));
  EXPECT_EQ(NearestPassable(map.passable, CellIndex(16, 16), 2), std::nullopt);
}

// A walled room with a 4-cell opening in its east wall onto the unknown.
TEST(FrontiersTest, FindsTheOpeningOfARoom) {
  Grid2D<uint8_t> g = UnknownMap(30, 20);
  Room(&g, 2, 2, 12, 12);
  Fill(&g, 12, 5, 13, 9, kFreeCell);
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  const std::vector<CellIndex> robot = {CellIndex(5, 5)};
  const std::vector<Frontier> f = DetectFrontiers(map, robot);
  ASSERT_THAT(f, SizeIs(1));
  EXPECT_THAT(f[0].cells, ElementsAre(IsCell(12, 5), IsCell(12, 6), IsCell(12, 7), IsCell(12, 8)));
  EXPECT_NEAR(f[0].centroid.x(), 1.25, 1e-9);
  EXPECT_NEAR(f[0].centroid.y(), 0.70, 1e-9);
  // (12, 5) and (12, 8) touch the jambs; of the two central cells the lower wins the tie.
  EXPECT_THAT(f[0].target, IsCell(12, 6));
}

// An unknown 3x3 block inside a room: one frontier around it (the corner
// cells only touch it diagonally), clustered through the diagonals; the
// centroid is in the unknown, the target on the frontier.
TEST(FrontiersTest, ClustersARingWithEightConnectivity) {
  Grid2D<uint8_t> g = UnknownMap(20, 20);
  Room(&g, 1, 1, 19, 19);
  Fill(&g, 9, 9, 12, 12, kUnknownCell);
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  const std::vector<Frontier> f = DetectFrontiers(map, std::vector<CellIndex>{CellIndex(3, 3)});
  ASSERT_THAT(f, SizeIs(1));
  EXPECT_THAT(f[0].cells, SizeIs(12));
  EXPECT_NEAR(f[0].centroid.x(), 1.05, 1e-9);
  EXPECT_NEAR(f[0].centroid.y(), 1.05, 1e-9);
  EXPECT_THAT(f[0].target, IsCell(10, 8));
}

TEST(FrontiersTest, SeparateOpeningsAreSeparateFrontiers) {
  Grid2D<uint8_t> g = UnknownMap(30, 30);
  Room(&g, 2, 2, 20, 20);
  Fill(&g, 20, 5, 21, 10, kFreeCell);   // East.
  Fill(&g, 10, 20, 15, 21, kFreeCell);  // North.
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  const std::vector<Frontier> f = DetectFrontiers(map, std::vector<CellIndex>{CellIndex(5, 5)});
  ASSERT_THAT(f, SizeIs(2));
  EXPECT_EQ(f[0].target.x(), 20);  // Scan order: the east one starts lower.
  EXPECT_EQ(f[1].target.y(), 20);
}

TEST(FrontiersTest, DropsClustersBelowTheMinimumSize) {
  Grid2D<uint8_t> g = UnknownMap(20, 20);
  Room(&g, 1, 1, 19, 19);
  g.at(10, 10) = kUnknownCell;  // Four frontier cells around it.
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  const std::vector<CellIndex> robot = {CellIndex(3, 3)};
  EXPECT_THAT(DetectFrontiers(map, robot, {.min_size = 0.4}), SizeIs(1));
  EXPECT_THAT(DetectFrontiers(map, robot, {.min_size = 0.5}), SizeIs(0));
}

// Two rooms joined by a gap in their common wall. The east room opens onto
// the unknown, and so does the west room where the robot is. A 2-cell (0.2 m)
// gap is narrower than the robot (2 x 0.15 m inflation leaves no passable
// cell), so the east frontier does not count; a 4-cell gap lets it through.
TEST(FrontiersTest, ExcludesAFrontierBehindATooNarrowGap) {
  for (const int gap : {2, 4}) {
    Grid2D<uint8_t> g = UnknownMap(50, 20);
    Room(&g, 2, 2, 20, 18);
    Room(&g, 21, 2, 40, 18);
    Fill(&g, 20, 8, 21, 8 + gap, kFreeCell);
    Fill(&g, 40, 6, 41, 14, kFreeCell);  // East room's opening.
    Fill(&g, 1, 6, 2, 14, kFreeCell);    // West room's opening.
    const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
    const std::vector<Frontier> f = DetectFrontiers(map, std::vector<CellIndex>{CellIndex(10, 10)});
    if (gap == 2) {
      ASSERT_THAT(f, SizeIs(1));
      EXPECT_EQ(f[0].target.x(), 1);
      // Without robots, reachability is not checked: both have passable cells.
      EXPECT_THAT(DetectFrontiers(map, {}), SizeIs(2));
    } else {
      EXPECT_THAT(f, SizeIs(2));
    }
  }
}

// A frontier whose every cell is within the inflation of a wall (a 2-cell
// opening) cannot be reached by the footprint.
TEST(FrontiersTest, ExcludesAFrontierWithNoPassableCell) {
  Grid2D<uint8_t> g = UnknownMap(30, 20);
  Room(&g, 2, 2, 12, 12);
  Fill(&g, 12, 5, 13, 7, kFreeCell);
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  EXPECT_THAT(DetectFrontiers(map, std::vector<CellIndex>{CellIndex(5, 5)}, {.min_size = 0.1}),
              SizeIs(0));
}

}  // namespace
}  // namespace cartomatic::exploration
