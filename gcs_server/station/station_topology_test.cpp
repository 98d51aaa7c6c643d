#include "gcs_server/station/station_topology.h"

#include <gtest/gtest.h>

#include "shared/core/map_tiles.h"

namespace cartomatic::gcs {
namespace {

// Two 4 x 4 m rooms with a 0.9 m door between them, 5 cm cells; `door`
// false closes it.
Grid2D<uint8_t> TwoRooms(bool door) {
  Grid2D<uint8_t> g(MapLimits(0.05, Eigen::Vector2d::Zero(), 200, 120), kUnknownCell);
  for (int j = 17; j < 103; ++j) {
    for (int i = 17; i < 183; ++i) {
      const bool wall = j < 20 || j >= 100 || i < 20 || i >= 180 || (i >= 98 && i < 101);
      g.at(i, j) = wall ? 100 : 0;
    }
  }
  if (door) {
    for (int j = 50; j < 68; ++j) {
      for (int i = 98; i < 101; ++i) g.at(i, j) = 0;
    }
  }
  return g;
}

TEST(StationTopologyTest, RateLimitedAndVersioned) {
  ManualClock clock;
  StationTopologyOptions o;
  o.min_interval = std::chrono::seconds(5);
  StationTopology topology(o, &clock);
  EXPECT_EQ(topology.Fresh(false), nullptr);  // Nothing yet.
  auto first = topology.Update(TwoRooms(true), false);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ((*first)->version, 1u);
  EXPECT_EQ((*first)->topology.spaces.size(), 2u);
  EXPECT_EQ((*first)->topology.doors.size(), 1u);
  // Within the interval the cached result serves; a final request does not.
  clock.Advance(std::chrono::seconds(1));
  EXPECT_EQ(topology.Fresh(false), *first);
  EXPECT_EQ(topology.Fresh(true), nullptr);
  clock.Advance(std::chrono::seconds(5));
  EXPECT_EQ(topology.Fresh(false), nullptr);
  // The same map again: same version.
  auto same = topology.Update(TwoRooms(true), false);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ((*same)->version, 1u);
  // The door closes: a new version without the door.
  auto closed = topology.Update(TwoRooms(false), true);
  ASSERT_TRUE(closed.ok());
  EXPECT_EQ((*closed)->version, 2u);
  EXPECT_TRUE((*closed)->final);
  EXPECT_TRUE((*closed)->topology.doors.empty());
  EXPECT_EQ(topology.Fresh(true), *closed);
}

TEST(StationTopologyTest, EmptyMapIsAnError) {
  ManualClock clock;
  StationTopology topology({}, &clock);
  const auto r = topology.Update(Grid2D<uint8_t>(), false);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().ToString().find("empty"), std::string::npos);
}

}  // namespace
}  // namespace cartomatic::gcs
