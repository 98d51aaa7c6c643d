#include "robot/sim/building_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

TEST(BuildingGeneratorTest, YardSurroundsTheBuildingAndLeadsInThroughTheEntrance) {
  BuildingOptions o;
  o.rooms = 6;
  o.length = 18.0;
  o.resolution = 0.05;
  o.wall_cells = 3;
  o.yard = 30.0;
  const Building b = GenerateBuilding(o);
  // The start is in the open: no wall or outside cell within 14 m (half the
  // yard, less the rounding), and the rooms are reachable from it.
  const MapLimits& limits = b.occupancy.limits();
  double nearest = 1e9;
  for (int j = 0; j < limits.height(); ++j) {
    for (int i = 0; i < limits.width(); ++i) {
      if (b.occupancy.at(i, j) == 0) continue;
      nearest = std::min(nearest, (limits.CellCenter(CellIndex(i, j)) - b.start).norm());
    }
  }
  EXPECT_GT(nearest, 14.0);
  EXPECT_LT(nearest, 15.5);
  ExpectAllRoomsReachable(o);
  // The perimeter wall closes the yard: the grid's border cells are walls or
  // outside, never free.
  for (int i = 0; i < limits.width(); ++i) {
    EXPECT_NE(b.occupancy.at(i, 0), 0);
    EXPECT_NE(b.occupancy.at(i, limits.height() - 1), 0);
  }
  // The yard and its wall add to each side; the building inside is the same.
  BuildingOptions plain = o;
  plain.yard = 0.0;
  const Building inner = GenerateBuilding(plain);
  const int added = 600 + o.wall_cells;  // 30 m of yard at 0.05 m, and the perimeter wall.
  ASSERT_EQ(limits.width(), inner.occupancy.limits().width() + 2 * added);
  ASSERT_EQ(limits.height(), inner.occupancy.limits().height() + 2 * added);
  int differ = 0;
  for (int j = 0; j < inner.occupancy.limits().height(); ++j) {
    for (int i = 0; i < inner.occupancy.limits().width(); ++i) {
      const uint8_t a = inner.occupancy.at(i, j), y = b.occupancy.at(i + added, j + added);
      differ += a != y && !(a == 255 && y == 0);  // Outside became yard.
    }
  }
  EXPECT_EQ(differ, o.wall_cells * std::lround(o.door_width / o.resolution));  // The entrance.
}

// Issue 17 §4: the whole hospital floor — >= 8,000 m² of floor, 100+ rooms,
// every room reachable from the start in the first wing, both spines open.
TEST(BuildingGeneratorTest, HospitalFloorHasEightThousandSquareMetresInFiveWings) {
  for (uint64_t seed : {1, 7}) {
    const BuildingOptions o = HospitalFloorOptions(seed);
    const Building b = GenerateBuilding(o);
    int64_t free = 0;
    for (uint8_t v : b.occupancy.data()) free += v == 0;
    const double area = free * o.resolution * o.resolution;
    EXPECT_GT(area, 8000.0) << "seed " << seed;
    EXPECT_LT(area, 10000.0) << "seed " << seed;
    EXPECT_EQ(b.rooms.size(), 120u);
    EXPECT_EQ(b.corridors.size(), 5u);
    ASSERT_EQ(b.spines.size(), 2u);
    ASSERT_EQ(b.room_wing.size(), b.rooms.size());
    EXPECT_EQ(b.room_wing.front(), 0);
    EXPECT_EQ(b.room_wing.back(), 4);
    for (size_t r = 0; r < b.rooms.size(); ++r) {
      // Each room lies against its own wing's corridor (one wall between).
      const Eigen::AlignedBox2d& hall = b.corridors[static_cast<size_t>(b.room_wing[r])];
      const double gap = std::min(std::abs(b.rooms[r].min().y() - hall.max().y()),
                                  std::abs(hall.min().y() - b.rooms[r].max().y()));
      EXPECT_NEAR(gap, o.wall_cells * o.resolution, 1e-6) << "room " << r;
    }
    for (const Eigen::AlignedBox2d& spine : b.spines) {
      EXPECT_GT(spine.sizes().y(), 60.0);  // From the first wing's corridor to the last's.
      EXPECT_EQ(b.occupancy.at(b.occupancy.limits().WorldToCell(spine.center())), 0);
    }
    ExpectAllRoomsReachable(o);
  }
}

TEST(BuildingGeneratorTest, OneWingIsTheSingleCorridorBuilding) {
  BuildingOptions o;
  o.seed = 5;
  const Building one = GenerateBuilding(o);
  EXPECT_TRUE(one.spines.empty());
  ASSERT_EQ(one.corridors.size(), 1u);
  EXPECT_TRUE(one.corridors[0].isApprox(one.corridor));
  // Two wings: the first wing's rooms are drawn first from the same seed, so
  // they are the single building's rooms shifted east by the spine.
  o.wings = 2;
  const Building two = GenerateBuilding(o);
  ASSERT_EQ(two.rooms.size(), 2 * one.rooms.size());
  const double shift = o.corridor_width + o.wall_cells * o.resolution;
  for (size_t r = 0; r < one.rooms.size(); ++r) {
    EXPECT_NEAR(two.rooms[r].min().x(), one.rooms[r].min().x() + shift, 1e-6);
    EXPECT_NEAR(two.rooms[r].min().y(), one.rooms[r].min().y(), 1e-6);
    EXPECT_NEAR(two.rooms[r].sizes().x(), one.rooms[r].sizes().x(), 1e-6);
  }
  ExpectAllRoomsReachable(o);
}

}  // namespace
}  // namespace cartomatic::sim
