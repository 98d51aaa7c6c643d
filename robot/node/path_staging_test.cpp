#include "robot/node/path_staging.h"

#include <gmock/gmock.h>

namespace cartomatic::node {
namespace {

using ::testing::Optional;

// 20 m x 20 m at 10 cm, nothing passable.
Grid2D<uint8_t> Blocked() {
  return Grid2D<uint8_t>(MapLimits(0.1, Eigen::Vector2d::Zero(), 200, 200), 0);
}

// Carves a passable axis-aligned band 3 cells wide from `a` to `b` (world, m).
void Carve(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Grid2D<uint8_t>* map) {
  const MapLimits& limits = map->limits();
  const CellIndex ca = limits.WorldToCell(a.cwiseMin(b));
  const CellIndex cb = limits.WorldToCell(a.cwiseMax(b));
  for (int j = ca.y() - 1; j <= cb.y() + 1; ++j) {
    for (int i = ca.x() - 1; i <= cb.x() + 1; ++i) map->at(i, j) = 1;
  }
}

MATCHER_P2(IsNearPoint, expected, tol, "") {
  *result_listener << "(" << arg.x() << ", " << arg.y() << ")";
  return (arg - expected).norm() <= tol;
}

TEST(PathStagingTest, AFarGoalIsReachedInStagesAlongThePath) {
  // An L-shaped corridor: 14 m east, then 9 m north; the goal is 16.6 m away
  // in a straight line and 23 m along the corridor.
  Grid2D<uint8_t> map = Blocked();
  Carve(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(15.0, 1.0), &map);
  Carve(Eigen::Vector2d(15.0, 1.0), Eigen::Vector2d(15.0, 10.0), &map);
  const std::optional<Eigen::Vector2d> waypoint =
      StageWaypoint(map, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(15.0, 10.0));
  // 10 m along the corridor from the start (within its 3-cell width: the path
  // takes the inner side towards the turn).
  EXPECT_THAT(waypoint, Optional(IsNearPoint(Eigen::Vector2d(11.0, 1.0), 0.25)));
  // From there, the rest (13 m along the path but 9.8 m straight) goes in one.
  EXPECT_EQ(StageWaypoint(map, *waypoint, Eigen::Vector2d(15.0, 10.0)), std::nullopt);
}

TEST(PathStagingTest, StagePathReportsTheDistanceAlongThePath) {
  Grid2D<uint8_t> map = Blocked();
  Carve(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(15.0, 1.0), &map);
  Carve(Eigen::Vector2d(15.0, 1.0), Eigen::Vector2d(15.0, 10.0), &map);
  // The L: 14 m + 9 m along the corridor (8-connected, cutting the corner).
  const PathStage far = StagePath(map, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(15.0, 10.0));
  ASSERT_TRUE(far.waypoint.has_value());
  EXPECT_THAT(far.path_distance, Optional(::testing::DoubleNear(23.0, 0.5)));
  // 13 m along the way but 9.8 m straight: no wavefront, no distance.
  const PathStage near = StagePath(map, *far.waypoint, Eigen::Vector2d(15.0, 10.0));
  EXPECT_EQ(near.waypoint, std::nullopt);
  EXPECT_EQ(near.path_distance, std::nullopt);
  // 17 m along a straight corridor: the straight line, measured.
  Carve(Eigen::Vector2d(1.0, 15.0), Eigen::Vector2d(19.0, 15.0), &map);
  const PathStage line = StagePath(map, Eigen::Vector2d(1.0, 15.0), Eigen::Vector2d(18.0, 15.0));
  EXPECT_TRUE(line.waypoint.has_value());
  EXPECT_THAT(line.path_distance, Optional(::testing::DoubleNear(17.0, 0.2)));
  EXPECT_FALSE(far.no_path);
  EXPECT_FALSE(near.no_path);  // Not measured is not "no path".
  // No path (another corridor): nothing measured, and said so.
  const PathStage none = StagePath(map, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(19.0, 15.0));
  EXPECT_EQ(none.path_distance, std::nullopt);
  EXPECT_EQ(none.waypoint, std::nullopt);
  EXPECT_TRUE(none.no_path);
  // A goal in the wall (nothing passable within 3 cells): unknown, not "no path".
  EXPECT_FALSE(StagePath(map, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(19.0, 8.0)).no_path);
}

TEST(PathStagingTest, TheStageLengthIsAParameter) {
  Grid2D<uint8_t> map = Blocked();
  Carve(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(19.0, 1.0), &map);
  EXPECT_THAT(StageWaypoint(map, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(19.0, 1.0), 5.0),
              Optional(IsNearPoint(Eigen::Vector2d(6.0, 1.0), 0.15)));
}

TEST(PathStagingTest, NearGoalsAndGoalsWithoutAPathGoInOne) {
  Grid2D<uint8_t> map = Blocked();
  Carve(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(19.0, 1.0), &map);
  // 11 m: less than 1.2 stages.
  EXPECT_EQ(StageWaypoint(map, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(12.0, 1.0)),
            std::nullopt);
  // No path to a goal in another corridor: A* reports the failure.
  Carve(Eigen::Vector2d(1.0, 15.0), Eigen::Vector2d(19.0, 15.0), &map);
  EXPECT_EQ(StageWaypoint(map, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(19.0, 15.0)),
            std::nullopt);
  // A goal in the wall, more than 3 cells from passable space: the same.
  EXPECT_EQ(StageWaypoint(map, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(19.0, 8.0)),
            std::nullopt);
}

TEST(PathStagingTest, AGoalNearInAStraightLineGoesInOneHoweverLongThePath) {
  // A U: 4 m apart across the wall, 34 m around it.
  Grid2D<uint8_t> map = Blocked();
  Carve(Eigen::Vector2d(2.0, 1.0), Eigen::Vector2d(17.0, 1.0), &map);
  Carve(Eigen::Vector2d(17.0, 1.0), Eigen::Vector2d(17.0, 5.0), &map);
  Carve(Eigen::Vector2d(2.0, 5.0), Eigen::Vector2d(17.0, 5.0), &map);
  EXPECT_EQ(StageWaypoint(map, Eigen::Vector2d(2.0, 1.0), Eigen::Vector2d(2.0, 5.0)), std::nullopt);
}

}  // namespace
}  // namespace cartomatic::node
