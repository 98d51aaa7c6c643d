#include "robot/exploration/cost_matrix.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>
#include <random>

#include "robot/exploration/minpos_allocator.h"
#include "robot/exploration/test_maps.h"

namespace cartomatic::exploration {
namespace {

using namespace ::cartomatic::exploration::testing;

const ExplorationMapOptions kMapOptions{.robot_radius = 0.15};

TEST(CostMatrixTest, RankCountsOnlyStrictlyCloserRobots) {
  CostMatrix c(4, 1);
  c.at(0, 0) = 5.0f;
  c.at(1, 0) = 5.0f;  // A tie is not closer.
  c.at(2, 0) = 4.0f;
  c.at(3, 0) = CostMatrix::kInfinity;
  EXPECT_EQ(Rank(c, 0, 0), 1);
  EXPECT_EQ(Rank(c, 2, 0), 0);
  EXPECT_EQ(Rank(c, 3, 0), 3);
}

// A straight corridor opening onto the unknown at its east end: the cost is
// the path length to the nearest passable frontier cell.
TEST(CostMatrixTest, CostIsThePathLengthToTheFrontier) {
  Grid2D<uint8_t> g = UnknownMap(60, 12);
  Room(&g, 1, 2, 50, 9);
  Fill(&g, 50, 3, 51, 8, kFreeCell);  // Opening: frontier cells (50, 3..7).
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  const std::vector<CellIndex> robots = {CellIndex(10, 5), CellIndex(30, 4)};
  const std::vector<Frontier> f = DetectFrontiers(map, robots);
  ASSERT_EQ(f.size(), 1u);
  const CostMatrix from_frontiers = CostsFromFrontierWavefronts(map.passable, robots, 1, f);
  const CostMatrix from_robots = CostsFromRobotWavefronts(map.passable, robots, f);
  EXPECT_NEAR(from_robots.at(0, 0), 4.0, 1e-5);  // (10, 5) -> (50, 5).
  EXPECT_NEAR(from_robots.at(1, 0), 2.0, 1e-5);  // (30, 4) -> (50, 4).
  EXPECT_EQ(from_frontiers.at(1, 0), from_robots.at(1, 0));
  // Robot 0 is farther than robot 1, the deciding one: the stopped wave need not reach it.
  EXPECT_GE(from_frontiers.at(0, 0), from_frontiers.at(1, 0));
}

// Random rooms and unknown patches: for every deciding robot the paper's
// frontier wavefronts and the robot wavefronts give the same own costs, the
// same ranks and the same MinPos choice.
TEST(CostMatrixTest, FrontierAndRobotWavefrontsGiveTheSameRanks) {
  for (uint32_t seed = 0; seed < 6; ++seed) {
    std::mt19937 rng(seed);
    Grid2D<uint8_t> g = UnknownMap(90, 60);
    Room(&g, 1, 1, 89, 59);
    for (int b = 0; b < 25; ++b) {  // Wall blocks.
      const int i = 3 + static_cast<int>(rng() % 80), j = 3 + static_cast<int>(rng() % 50);
      Fill(&g, i, j, i + 1 + static_cast<int>(rng() % 8), j + 1 + static_cast<int>(rng() % 8),
           kWallCell);
    }
    for (int b = 0; b < 12; ++b) {  // Unexplored patches.
      const int i = 3 + static_cast<int>(rng() % 80), j = 3 + static_cast<int>(rng() % 50);
      Fill(&g, i, j, i + 2 + static_cast<int>(rng() % 6), j + 2 + static_cast<int>(rng() % 6),
           kUnknownCell);
    }
    const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
    std::vector<CellIndex> robots;
    while (robots.size() < 6) {
      const CellIndex c(static_cast<int>(rng() % 90), static_cast<int>(rng() % 60));
      if (map.passable.at(c)) robots.push_back(c);
    }
    const std::vector<Frontier> f = DetectFrontiers(map, robots);
    ASSERT_GT(f.size(), 3u) << "seed " << seed;
    const CostMatrix full = CostsFromRobotWavefronts(map.passable, robots, f);
    for (int own = 0; own < static_cast<int>(robots.size()); ++own) {
      const CostMatrix paper = CostsFromFrontierWavefronts(map.passable, robots, own, f);
      for (int j = 0; j < static_cast<int>(f.size()); ++j) {
        ASSERT_EQ(paper.at(own, j), full.at(own, j)) << "seed " << seed << " frontier " << j;
        ASSERT_EQ(Rank(paper, own, j), Rank(full, own, j)) << "seed " << seed << " frontier " << j;
        for (int k = 0; k < static_cast<int>(robots.size()); ++k) {
          if (full.at(k, j) < full.at(own, j)) {
            ASSERT_EQ(paper.at(k, j), full.at(k, j));
          } else {
            ASSERT_GE(paper.at(k, j), full.at(own, j));
          }
        }
      }
      const Result<Assignment> a = AssignMinPos(paper, own, f);
      const Result<Assignment> b = AssignMinPos(full, own, f);
      ASSERT_EQ(a.ok(), b.ok());
      if (a.ok()) {
        EXPECT_EQ(a->frontier, b->frontier) << "seed " << seed << " robot " << own;
      }
    }
  }
}

}  // namespace
}  // namespace cartomatic::exploration
