#include "robot/node/path_check.h"

#include <gtest/gtest.h>

#include <random>

#include "robot/planning/lattice_planner.h"
#include "shared/core/distance_map.h"

namespace cartomatic::node {
namespace {

// 6 m x 4 m at `resolution`, known free.
Grid2D<uint8_t> FreeRoom(double resolution) {
  return Grid2D<uint8_t>(MapLimits(resolution, Eigen::Vector2d::Zero(),
                                   static_cast<int>(std::lround(6.0 / resolution)),
                                   static_cast<int>(std::lround(4.0 / resolution))),
                         0);
}

// A straight trajectory along y = 2 from x = 1 to x = 5, samples 0.1 m apart.
planning::Trajectory Straight() {
  planning::Trajectory t;
  for (int k = 0; k <= 40; ++k) {
    planning::TrajectoryPoint p;
    p.t = 0.2 * k;
    p.pose = Pose2(Eigen::Vector2d(1.0 + 0.1 * k, 2.0), 0.0);
    p.v = 0.5;
    t.push_back(p);
  }
  return t;
}

void SetAt(Grid2D<uint8_t>* map, const Eigen::Vector2d& p, uint8_t v) {
  map->at(map->limits().WorldToCell(p)) = v;
}

TEST(PathCheckTest, AFreeMapKeepsThePath) {
  const PathCheck c = CheckPath(FreeRoom(0.1), Straight(), 0, {1.0, 2.0}, {});
  EXPECT_EQ(c.verdict, PathVerdict::kClear);
}

TEST(PathCheckTest, AWallSeenWithinTheInflationAheadBlocksIt) {
  Grid2D<uint8_t> map = FreeRoom(0.1);
  SetAt(&map, {3.05, 2.15}, 100);  // 0.1 m beside the path (cell centres), inflation 0.2 m.
  const PathCheck c = CheckPath(map, Straight(), 0, {1.0, 2.0}, {});
  EXPECT_EQ(c.verdict, PathVerdict::kBlocked);
  EXPECT_NEAR(Straight()[c.blocked_at].pose.x(), 2.9, 0.15);
  // Already behind the robot: no longer checked.
  EXPECT_EQ(CheckPath(map, Straight(), 30, {4.0, 2.0}, {}).verdict, PathVerdict::kClear);
}

TEST(PathCheckTest, OnlyKnownCellsAtTheThresholdAreObstacles) {
  Grid2D<uint8_t> map = FreeRoom(0.1);
  SetAt(&map, {3.05, 2.05}, kUnknownCell);  // Unknown is not an obstacle.
  SetAt(&map, {3.55, 2.05}, 64);            // Below the 65 % threshold.
  SetAt(&map, {4.05, 2.45}, 100);           // 0.4 m off the path.
  EXPECT_EQ(CheckPath(map, Straight(), 0, {1.0, 2.0}, {}).verdict, PathVerdict::kClear);
  SetAt(&map, {3.55, 2.05}, 65);
  EXPECT_EQ(CheckPath(map, Straight(), 0, {1.0, 2.0}, {}).verdict, PathVerdict::kBlocked);
}

TEST(PathCheckTest, ARobotAwayFromThePathOrAPathOffTheMapIsNotKept) {
  EXPECT_EQ(CheckPath(FreeRoom(0.1), Straight(), 5, {1.5, 2.5}, {}).verdict, PathVerdict::kOffPath);
  EXPECT_EQ(CheckPath(FreeRoom(0.1), Straight(), 41, {5.0, 2.0}, {}).verdict, PathVerdict::kNoPath);
  planning::Trajectory out = Straight();
  out.back().pose = Pose2(Eigen::Vector2d(6.5, 2.0), 0.0);  // Beyond the map's edge.
  EXPECT_EQ(CheckPath(FreeRoom(0.1), out, 0, {1.0, 2.0}, {}).verdict, PathVerdict::kBlocked);
}

// The check is the planner's clearance test: on random maps, a one-point path
// is clear exactly where LatticePlanner::IsClear says so.
TEST(PathCheckTest, AgreesWithThePlannersClearanceOnRandomMaps) {
  std::mt19937 rng(17);
  for (const double resolution : {0.05, 0.1}) {
    for (int trial = 0; trial < 20; ++trial) {
      Grid2D<uint8_t> map = FreeRoom(resolution);
      std::uniform_int_distribution<size_t> cell(0, map.data().size() - 1);
      std::uniform_int_distribution<int> value(0, 100);
      for (int k = 0; k < 60; ++k) map.data()[cell(rng)] = static_cast<uint8_t>(value(rng));
      for (int k = 0; k < 60; ++k) map.data()[cell(rng)] = kUnknownCell;
      Grid2D<uint8_t> obstacles(map.limits(), 0);
      for (size_t k = 0; k < map.data().size(); ++k) {
        obstacles.data()[k] = map.data()[k] != kUnknownCell && map.data()[k] >= 65;
      }
      planning::LatticePlannerOptions options;
      const planning::LatticePlanner planner(
          DistanceMap::ComputeExact(obstacles, options.inflation_radius + 0.5), options);
      std::uniform_real_distribution<double> x(0.0, 6.0), y(0.0, 4.0);
      int clear = 0;
      for (int k = 0; k < 400; ++k) {
        const Eigen::Vector2d p(x(rng), y(rng));
        planning::TrajectoryPoint point;
        point.pose = Pose2(p, 0.0);
        const bool kept = CheckPath(map, {point}, 0, p, {}).verdict == PathVerdict::kClear;
        ASSERT_EQ(kept, planner.IsClear(p))
            << "at (" << p.x() << ", " << p.y() << "), resolution " << resolution;
        clear += kept;
      }
      EXPECT_GT(clear, 40);  // Both outcomes exercised.
      EXPECT_LT(clear, 390);
    }
  }
}

}  // namespace
}  // namespace cartomatic::node
