#include "robot/sim/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "robot/sim/building_generator.h"
#include "robot/sim/geometry.h"
#include "robot/sim/test_worlds.h"
#include "shared/io/ros_map.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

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

// Issue 17 §6: the default start on plans drawn with their surroundings.

// Free cells 4-connected to the image border (the exact free space, not the
// gap-based surroundings of World::DefaultStartPoint).
Grid2D<uint8_t> ConnectedToBorder(const World& world) {
  const MapLimits& l = world.limits();
  Grid2D<uint8_t> seen(l, 0);
  std::vector<CellIndex> stack;
  const auto push = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= l.width() || j >= l.height()) return;
    if (seen.at(i, j) != 0 || world.IsWall(CellIndex(i, j))) return;
    seen.at(i, j) = 1;
    stack.emplace_back(i, j);
  };
  for (int i = 0; i < l.width(); ++i) {
    push(i, 0);
    push(i, l.height() - 1);
  }
  for (int j = 0; j < l.height(); ++j) {
    push(0, j);
    push(l.width() - 1, j);
  }
  while (!stack.empty()) {
    const CellIndex c = stack.back();
    stack.pop_back();
    push(c.x() + 1, c.y());
    push(c.x() - 1, c.y());
    push(c.x(), c.y() + 1);
    push(c.x(), c.y() - 1);
  }
  return seen;
}

bool Outside(const Grid2D<uint8_t>& border, const Eigen::Vector2d& p) {
  return border.at(border.limits().WorldToCell(p)) != 0;
}

// A generated building (doors 0.9 m) with `pad` m of free ground around it
// out to the image border: the building's unknown outside becomes free.
Grid2D<uint8_t> BuildingInOpenGround(double pad, Building* building) {
  BuildingOptions o;
  o.rooms = 6;
  o.seed = 3;
  o.length = 24.0;
  *building = GenerateBuilding(o);
  const Grid2D<uint8_t>& b = building->occupancy;
  const double r = b.limits().resolution();
  const int extra = static_cast<int>(std::lround(pad / r));
  Grid2D<uint8_t> grid(MapLimits(r, b.limits().origin() - Eigen::Vector2d(extra * r, extra * r),
                                 b.width() + 2 * extra, b.height() + 2 * extra),
                       0);
  for (int j = 0; j < b.height(); ++j) {
    for (int i = 0; i < b.width(); ++i) {
      const uint8_t v = b.at(i, j);
      grid.at(i + extra, j + extra) = v == kUnknownOccupancy ? 0 : v;
    }
  }
  return grid;
}

TEST(DefaultStartTest, GeneratedBuildingInOpenGroundStartsInside) {
  Building building;
  const World world(BuildingInOpenGround(6.0, &building));
  const Grid2D<uint8_t> border = ConnectedToBorder(world);
  // The regression this guards against: the most open point is in the open ground.
  ASSERT_TRUE(Outside(border, world.MostClearPoint()));
  const Eigen::Vector2d start = world.DefaultStartPoint();
  EXPECT_FALSE(Outside(border, start)) << start.transpose();
  // Inside means in a room or the corridor of the generated building.
  bool in_building = building.corridor.contains(start);
  for (const Eigen::AlignedBox2d& room : building.rooms) in_building |= room.contains(start);
  EXPECT_TRUE(in_building) << start.transpose();
  const auto poses = world.StartArea(5);
  ASSERT_THAT(poses, IsOk());
  for (const Pose2& p : *poses) EXPECT_FALSE(Outside(border, p.translation()));
}

TEST(DefaultStartTest, PlanWithoutSurroundingsKeepsTheMostOpenPoint) {
  Grid2D<uint8_t> grid = testing::BoxRoom(8.0, 3.0, 0.05);
  testing::AddVerticalWall(grid, 40);
  const World world(std::move(grid));
  EXPECT_TRUE(world.DefaultStartPoint().isApprox(world.MostClearPoint()));
}

TEST(DefaultStartTest, OpenGroundOnlyFallsBackToTheMostOpenPoint) {
  // No wall at all: everything is surroundings, and the start stays usable.
  const World world(Grid2D<uint8_t>(MapLimits(0.1, Eigen::Vector2d::Zero(), 60, 40), 0));
  EXPECT_TRUE(world.DefaultStartPoint().isApprox(world.MostClearPoint()));
  EXPECT_THAT(world.StartArea(3), IsOk());
}

World LoadPlan(const std::string& yaml) {
  Result<io::LoadedMap> map = io::LoadRosMap(yaml);
  EXPECT_THAT(map, IsOk());
  return World(map.ok() ? std::move(map->occupancy)
                        : Grid2D<uint8_t>(MapLimits(0.1, Eigen::Vector2d::Zero(), 1, 1), 100));
}

TEST(DefaultStartTest, AutolabStartsInsideTheBuilding) {
  // Stage's autolab plan: the building with open ground out to the image
  // border on the north-east and the south (shared/data/maps).
  CARTO_REQUIRE_DATA_FILE(yaml, "maps/autolab.yaml");
  const World world = LoadPlan(yaml);
  const Grid2D<uint8_t> border = ConnectedToBorder(world);
  const int64_t outside = std::count(border.data().begin(), border.data().end(), 1);
  ASSERT_GT(outside, border.limits().num_cells() / 10) << "autolab has open ground around it";
  const Grid2D<uint8_t> surroundings = world.Surroundings();
  const int64_t taken = std::count(surroundings.data().begin(), surroundings.data().end(), 1);
  EXPECT_GT(taken, outside * 9 / 10);  // The open ground is found, strips along walls included.
  const Eigen::Vector2d start = world.DefaultStartPoint();
  EXPECT_FALSE(Outside(border, start)) << start.transpose();
  EXPECT_GT(world.Clearance(start), 1.0);  // Still an open place, not a corner.
  const auto poses = world.StartArea(5);
  ASSERT_THAT(poses, IsOk());
  for (const Pose2& p : *poses) EXPECT_FALSE(Outside(border, p.translation()));
}

TEST(DefaultStartTest, HospitalSectionKeepsItsStart) {
  // Open ground at two corners, the most open point already inside: the
  // default (the Fig. 6 benchmarks' start) is unchanged.
  CARTO_REQUIRE_DATA_FILE(yaml, "maps/hospital_section.yaml");
  const World world = LoadPlan(yaml);
  const Grid2D<uint8_t> border = ConnectedToBorder(world);
  EXPECT_FALSE(Outside(border, world.DefaultStartPoint()));
  EXPECT_TRUE(world.DefaultStartPoint().isApprox(world.MostClearPoint()));
}

TEST(DefaultStartTest, CaveIsAllSurroundingsAndKeepsTheMostOpenPoint) {
  // Obstacles in open ground out to the image border: nothing is inside.
  CARTO_REQUIRE_DATA_FILE(yaml, "maps/cave.yaml");
  const World world = LoadPlan(yaml);
  EXPECT_TRUE(world.DefaultStartPoint().isApprox(world.MostClearPoint()));
  EXPECT_THAT(world.StartArea(5), IsOk());
}

}  // namespace
}  // namespace cartomatic::sim
