#include "robot/sim/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "robot/sim/geometry.h"
#include "robot/sim/test_worlds.h"
#include "shared/testing/matchers.h"

namespace cartomatic::sim {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;

TEST(WallMaskTest, OccupiedAboveMapServerThresholdAndUnknownAreWalls) {
  Grid2D<uint8_t> grid(MapLimits(0.1, Eigen::Vector2d::Zero(), 4, 1), 0);
  grid.at(0, 0) = 64;
  grid.at(1, 0) = 65;
  grid.at(2, 0) = 100;
  grid.at(3, 0) = 255;
  const Grid2D<uint8_t> mask = WallMask(grid);
  EXPECT_EQ(mask.data(), (std::vector<uint8_t>{0, 1, 1, 1}));
}

TEST(WorldTest, OutsideTheGridIsWall) {
  const World world(testing::BoxRoom(2.0, 2.0, 0.05));
  EXPECT_TRUE(world.IsWall(Eigen::Vector2d(-1.0, 1.0)));
  EXPECT_TRUE(world.IsWall(Eigen::Vector2d(1.0, 5.0)));
  EXPECT_FALSE(world.IsWall(Eigen::Vector2d(1.0, 1.0)));
}

TEST(WorldTest, ClearanceIsALowerBoundWithinTwoCells) {
  const double res = 0.05;
  const World world(testing::BoxRoom(2.0, 2.0, res));
  // The inner free space is [0.05, 2.05]^2; at (0.55, 1.05) the west wall is 0.5 m away.
  const double c = world.Clearance(Eigen::Vector2d(0.55, 1.05));
  EXPECT_LE(c, 0.5);
  EXPECT_GE(c, 0.5 - 2 * res);
  EXPECT_EQ(world.Clearance(Eigen::Vector2d(0.01, 1.0)), 0.0);
}

TEST(WorldTest, SquareHitsOnePixelWallsAtAnyHeading) {
  const double res = 0.04;
  Grid2D<uint8_t> grid = testing::BoxRoom(4.0, 4.0, res);
  testing::AddVerticalWall(grid, 50);  // x in [2.0, 2.04).
  testing::AddDiagonalWall(grid, 10, 10, 30);
  const World world(std::move(grid));
  EXPECT_FALSE(world.SquareHitsWall(Pose2(2.0 - 0.126, 3.0, 0.0), 0.25));
  EXPECT_TRUE(world.SquareHitsWall(Pose2(2.0 - 0.124, 3.0, 0.0), 0.25));
  // At 45° the corner reaches 0.177 m.
  EXPECT_TRUE(world.SquareHitsWall(Pose2(2.0 - 0.17, 3.0, std::numbers::pi / 4), 0.25));
  EXPECT_FALSE(world.SquareHitsWall(Pose2(2.0 - 0.18, 3.0, std::numbers::pi / 4), 0.25));
  // Straddling the diagonal staircase (cells (10+k, 10+k)).
  EXPECT_TRUE(world.SquareHitsWall(Pose2(0.8, 0.8, 0.3), 0.25));
  EXPECT_FALSE(world.SquareHitsWall(Pose2(0.8 + 0.3, 0.8 - 0.3, 0.0), 0.25));
}

TEST(WorldTest, StartAreaIsARowOfClearPosesWithTheRequestedSpacing) {
  const World world(testing::BoxRoom(6.0, 6.0, 0.05));
  const Result<std::vector<Pose2>> poses = world.StartArea(5, Eigen::Vector2d(3.0, 3.0));
  ASSERT_THAT(poses, IsOk());
  ASSERT_EQ(poses->size(), 5u);
  for (size_t k = 0; k < poses->size(); ++k) {
    const Pose2& p = (*poses)[k];
    EXPECT_FALSE(world.SquareHitsWall(Pose2(p.translation(), p.theta()), 0.25 + 2 * 0.1));
    EXPECT_EQ(p.theta(), 0.0);
    if (k > 0) {
      EXPECT_NEAR((p.translation() - (*poses)[k - 1].translation()).norm(), 0.6, 1e-9);
    }
  }
  // One row, side by side (same x), centred on the requested point.
  EXPECT_NEAR((*poses)[0].x(), (*poses)[4].x(), 1e-9);
  EXPECT_NEAR((*poses)[2].y(), 3.0, 0.05);
}

TEST(WorldTest, StartAreaFallsBackToColumnsInACorridorAndIsDeterministic) {
  // A 1.2 m wide, 8 m long corridor along x, robots facing along it.
  const World world(testing::BoxRoom(8.0, 1.2, 0.05));
  StartAreaOptions options;
  const auto a = world.StartArea(4, Eigen::Vector2d(1.0, 0.6), options);
  const auto b = world.StartArea(4, Eigen::Vector2d(1.0, 0.6), options);
  ASSERT_THAT(a, IsOk());
  ASSERT_THAT(b, IsOk());
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ((*a)[k].translation(), (*b)[k].translation());
    EXPECT_GE(world.Clearance((*a)[k].translation()), CircumscribedRadius(0.25) + 0.1);
  }
  // Too narrow for two side by side: one column, one behind the other.
  EXPECT_NEAR((*a)[0].y(), (*a)[3].y(), 1e-9);
}

TEST(WorldTest, StartAreaFailsWhenNothingFits) {
  const World world(testing::BoxRoom(1.0, 1.0, 0.05));
  EXPECT_THAT(world.StartArea(5, Eigen::Vector2d(0.5, 0.5)),
              StatusIs(StatusCode::kNotFound, ::testing::HasSubstr("5 robots")));
}

TEST(WorldTest, StartAreaWithoutAPointUsesTheMostOpenPlace) {
  Grid2D<uint8_t> grid = testing::BoxRoom(8.0, 3.0, 0.05);
  testing::AddVerticalWall(grid, 40);  // A 2 m room west, a 6 m room east.
  const World world(std::move(grid));
  const auto poses = world.StartArea(3);
  ASSERT_THAT(poses, IsOk());
  for (const Pose2& p : *poses) EXPECT_GT(p.x(), 2.1);
}

TEST(WorldTest, NearestClearPoint) {
  const World world(testing::BoxRoom(4.0, 4.0, 0.05));
  const auto p = world.NearestClearPoint(Eigen::Vector2d(0.1, 2.0), 0.5, 5.0);
  ASSERT_THAT(p, IsOk());
  EXPECT_GE(world.Clearance(*p), 0.5);
  EXPECT_LT(p->x(), 0.8);
  EXPECT_THAT(world.NearestClearPoint(Eigen::Vector2d(0.1, 2.0), 3.0, 5.0),
              StatusIs(StatusCode::kNotFound, ::testing::_));
}

}  // namespace
}  // namespace cartomatic::sim
