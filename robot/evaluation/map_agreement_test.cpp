#include "robot/evaluation/map_agreement.h"

#include <gmock/gmock.h>

#include "shared/core/map_tiles.h"

namespace cartomatic::evaluation {
namespace {

// A 4 x 4 m room at 0.05 m: free inside, walls on the border, unknown outside.
Grid2D<uint8_t> Room(double shift_x, double resolution = 0.05) {
  const MapLimits limits(resolution, Eigen::Vector2d(-1.0, -1.0),
                         static_cast<int>(6.0 / resolution), static_cast<int>(6.0 / resolution));
  Grid2D<uint8_t> g(limits, kUnknownCell);
  for (int j = 0; j < limits.height(); ++j) {
    for (int i = 0; i < limits.width(); ++i) {
      const Eigen::Vector2d p = limits.CellCenter(CellIndex(i, j)) - Eigen::Vector2d(shift_x, 0);
      const bool inside = p.x() > 0 && p.x() < 4 && p.y() > 0 && p.y() < 4;
      const bool wall = inside && (p.x() < resolution || p.x() > 4 - resolution ||
                                   p.y() < resolution || p.y() > 4 - resolution);
      if (inside) g.at(i, j) = wall ? 100 : 5;
    }
  }
  return g;
}

TEST(MapAgreementTest, IdenticalMapsAgree) {
  const MapAgreement r = CompareMaps(Room(0.0), Room(0.0));
  EXPECT_GT(r.both_known, 6000);
  EXPECT_EQ(r.conflicting, 0);
  EXPECT_DOUBLE_EQ(r.wall_match(), 1.0);
}

TEST(MapAgreementTest, AShiftedMapShowsConflictsAndUnmatchedWalls) {
  const MapAgreement small = CompareMaps(Room(0.05), Room(0.0));  // One cell: within tolerance.
  EXPECT_GT(small.wall_match(), 0.95);
  const MapAgreement large = CompareMaps(Room(0.30), Room(0.0));
  EXPECT_GT(large.conflict_fraction(), 0.02);
  EXPECT_LT(large.wall_match(), 0.75);  // The wall across the shift matches nothing.
}

TEST(MapAgreementTest, ComparesAcrossResolutions) {
  const MapAgreement r = CompareMaps(Room(0.0, 0.05), Room(0.0, 0.10));
  EXPECT_GT(r.both_known, 6000);
  EXPECT_GT(r.wall_match(), 0.95);
  EXPECT_LT(r.conflict_fraction(), 0.06);
}

TEST(MapAgreementTest, DisjointMapsShareNothing) {
  const MapAgreement r = CompareMaps(Room(0.0), Room(10.0));
  EXPECT_EQ(r.both_known, 0);
  EXPECT_DOUBLE_EQ(r.conflict_fraction(), 0.0);
}

}  // namespace
}  // namespace cartomatic::evaluation
