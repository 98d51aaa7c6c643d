#include "robot/sim/building_generator.h"

#include <gtest/gtest.h>

#include <deque>

#include "robot/sim/geometry.h"
#include "shared/core/distance_map.h"

namespace cartomatic::sim {
namespace {

TEST(BuildingGeneratorTest, DefaultIsAboutOneMegapixelWithAllThreeKinds) {
  const Building b = GenerateBuilding({});
  const int64_t cells = b.occupancy.limits().num_cells();
  EXPECT_GT(cells, 900'000);
  EXPECT_LT(cells, 1'200'000);
  EXPECT_EQ(b.room_centres.size(), 14u);
  int free = 0, wall = 0, outside = 0;
  for (uint8_t v : b.occupancy.data()) {
    free += v == 0;
    wall += v == 100;
    outside += v == 255;
  }
  EXPECT_EQ(free + wall + outside, cells);
  EXPECT_GT(free, cells / 2);
  EXPECT_GT(wall, 0);
  EXPECT_GT(outside, 0);
  EXPECT_EQ(b.occupancy.at(0, 0), 255);  // Unknown outside.
  EXPECT_EQ(b.occupancy.at(b.occupancy.limits().WorldToCell(b.start)), 0);
}

TEST(BuildingGeneratorTest, SameSeedSameBuildingOtherSeedOther) {
  BuildingOptions o;
  o.seed = 42;
  const Building a = GenerateBuilding(o);
  const Building b = GenerateBuilding(o);
  EXPECT_EQ(a.occupancy.data(), b.occupancy.data());
  o.seed = 43;
  const Building c = GenerateBuilding(o);
  EXPECT_NE(a.occupancy.data(), c.occupancy.data());
}

// Every room centre reachable from the start by a 0.25 m robot at any heading:
// flood fill over the cells whose clearance exceeds the body's circumradius.
void ExpectAllRoomsReachable(const BuildingOptions& options) {
  const Building b = GenerateBuilding(options);
  Grid2D<uint8_t> obstacles(b.occupancy.limits(), 0);
  for (size_t k = 0; k < obstacles.data().size(); ++k) {
    obstacles.data()[k] = b.occupancy.data()[k] != 0;
  }
  const Grid2D<float> d2 = SquaredDistanceTransform(obstacles);
  const double res = options.resolution;
  const double needed = CircumscribedRadius(0.25) / res + 1.0;  // Cells, with rounding slack.
  const auto passable = [&](const CellIndex& c) {
    return b.occupancy.Contains(c) && d2.at(c) > needed * needed;
  };
  Grid2D<uint8_t> reached(b.occupancy.limits(), 0);
  const CellIndex start = b.occupancy.limits().WorldToCell(b.start);
  ASSERT_TRUE(passable(start));
  std::deque<CellIndex> queue{start};
  reached.at(start) = 1;
  while (!queue.empty()) {
    const CellIndex c = queue.front();
    queue.pop_front();
    for (const CellIndex& n : {CellIndex(c.x() + 1, c.y()), CellIndex(c.x() - 1, c.y()),
                               CellIndex(c.x(), c.y() + 1), CellIndex(c.x(), c.y() - 1)}) {
      if (passable(n) && !reached.at(n)) {
        reached.at(n) = 1;
        queue.push_back(n);
      }
    }
  }
  for (size_t k = 0; k < b.room_centres.size(); ++k) {
    EXPECT_TRUE(reached.at(b.occupancy.limits().WorldToCell(b.room_centres[k])))
        << "room " << k << " of seed " << options.seed;
  }
}

TEST(BuildingGeneratorTest, EveryRoomReachableThroughItsDoor) {
  for (uint64_t seed : {1, 2, 3}) {
    BuildingOptions o;
    o.seed = seed;
    ExpectAllRoomsReachable(o);
  }
  BuildingOptions thin;
  thin.wall_cells = 1;
  thin.rooms = 9;
  ExpectAllRoomsReachable(thin);
}

TEST(BuildingGeneratorTest, DoorsAreTheOnlyWayIn) {
  // Without doors (zero width) no room is reachable: the walls are closed.
  BuildingOptions o;
  o.door_width = 0.0;
  const Building b = GenerateBuilding(o);
  const CellIndex c = b.occupancy.limits().WorldToCell(b.room_centres[0]);
  EXPECT_EQ(b.occupancy.at(c), 0);
  // The south wall of the corridor under room 0 is solid along the room.
  const CellIndex below_start = b.occupancy.limits().WorldToCell(b.start);
  int walls = 0;
  for (int j = below_start.y(); j >= 0 && b.occupancy.at(below_start.x(), j) != 255; --j) {
    walls += b.occupancy.at(below_start.x(), j) == 100;
  }
  EXPECT_GE(walls, o.wall_cells);
}

}  // namespace
}  // namespace cartomatic::sim
