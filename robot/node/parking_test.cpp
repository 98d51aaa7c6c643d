#include "robot/node/parking.h"

#include <gmock/gmock.h>

#include <cmath>
#include <vector>

namespace cartomatic::node {
namespace {

// A 6 x 4 m room at 0.1 m, every cell passable except the given discs
// (a parked peer: its body and the planner's inflation, 0.35 m).
Grid2D<uint8_t> Room(const std::vector<Eigen::Vector2d>& parked) {
  Grid2D<uint8_t> passable(MapLimits(0.1, Eigen::Vector2d(0.0, 0.0), 60, 40), 1);
  for (int j = 0; j < 40; ++j) {
    for (int i = 0; i < 60; ++i) {
      const Eigen::Vector2d p = passable.limits().CellCenter(CellIndex(i, j));
      for (const Eigen::Vector2d& q : parked) {
        if ((p - q).norm() < 0.35) passable.at(CellIndex(i, j)) = 0;
      }
    }
  }
  return passable;
}

TEST(NearestFreeParkingTest, AStartWalledInByParkedPeersGivesTheNearestFreePlace) {
  const Eigen::Vector2d home(3.05, 2.05);
  // Eight peers parked 0.6 m apart around the start (a block's inner place):
  // it is clear but closed in.
  std::vector<Eigen::Vector2d> peers;
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      if (di != 0 || dj != 0) peers.push_back(home + 0.6 * Eigen::Vector2d(di, dj));
    }
  }
  const Grid2D<uint8_t> passable = Room(peers);
  ASSERT_NE(passable.at(passable.limits().WorldToCell(home)), 0);
  const std::optional<Eigen::Vector2d> spot =
      NearestFreeParking(passable, Eigen::Vector2d(0.5, 0.5), home, peers, {.spacing = 0.6});
  ASSERT_TRUE(spot.has_value());
  // Outside the block, 0.6 m from every peer, and as near as that allows:
  // 0.6 m beyond the middle of a side (1.2 m from the start).
  for (const Eigen::Vector2d& q : peers) EXPECT_GE((*spot - q).norm(), 0.6);
  EXPECT_GT((*spot - home).norm(), 1.15);
  EXPECT_LT((*spot - home).norm(), 1.3);
}

TEST(NearestFreeParkingTest, AFreeStartIsItsOwnParking) {
  const Eigen::Vector2d home(3.05, 2.05);
  const std::vector<Eigen::Vector2d> peers = {{2.45, 2.05}};
  const std::optional<Eigen::Vector2d> spot =
      NearestFreeParking(Room(peers), Eigen::Vector2d(0.5, 0.5), home, peers);
  ASSERT_TRUE(spot.has_value());
  EXPECT_LT((*spot - home).norm(), 0.01);
}

TEST(NearestFreeParkingTest, NothingReachableWithinTheRadius) {
  // The robot is shut in a ring of peers far from its start.
  std::vector<Eigen::Vector2d> ring;
  for (int k = 0; k < 12; ++k) {
    const double a = k * 3.14159265 / 6.0;
    ring.emplace_back(1.0 + 0.5 * std::cos(a), 1.0 + 0.5 * std::sin(a));
  }
  const std::optional<Eigen::Vector2d> spot = NearestFreeParking(
      Room(ring), Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(5.0, 3.0), ring, {.max_radius = 1.0});
  EXPECT_FALSE(spot.has_value());
}

}  // namespace
}  // namespace cartomatic::node
