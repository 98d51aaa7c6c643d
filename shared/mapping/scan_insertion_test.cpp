#include "shared/mapping/scan_insertion.h"

#include <gmock/gmock.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>

namespace cartomatic::mapping {
namespace {

constexpr double kRes = 0.05;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The robots' log-odds model (slam::SlamOptions::occupancy): one hit makes an obstacle.
OccupancyGridOptions SlamOccupancy() {
  return {
      .hit_probability = 0.9, .miss_probability = 0.4, .min_log_odds = -2.0, .max_log_odds = 3.5};
}

OccupancyGrid Grid(const OccupancyGridOptions& occupancy = {}) {
  return OccupancyGrid::Covering(kRes, {-4.0, -4.0}, {12.0, 8.0}, occupancy);
}

double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }

// Free space measured by its last missed cell's centre ends within a cell or
// two before the point where it stops, never beyond it.
MATCHER_P(StopsAt, free_length, "") {
  *result_listener << "free space reaches " << arg << " m";
  return arg >= free_length - 2 * kRes && arg <= free_length + 0.5 * kRes;
}

// Beams from the origin at `angles` (rad) onto the wall y = wall_y; NaN drops a beam.
LaserScan WallScan(double first_angle, double increment, int beams, double wall_y,
                   int dropped = -1) {
  LaserScan scan;
  scan.angle_min = first_angle;
  scan.angle_increment = increment;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  for (int k = 0; k < beams; ++k) {
    const double a = scan.BeamAngle(k);
    scan.ranges.push_back(k == dropped ? static_cast<float>(kNaN)
                                       : static_cast<float>(wall_y / std::sin(a)));
  }
  return scan;
}

// How far along the middle beam of a three-beam scan free space reaches: the
// farthest cell (centre projected on the beam) that the middle beam missed:
// lower log-odds than in the grid that got only its two neighbours.
double MiddleBeamFreeExtent(const ScanInsertionOptions& options, double angle, double wall_y) {
  const double increment = DegToRad(0.25);
  OccupancyGrid all = Grid(), neighbours = Grid();
  const Pose2 sensor(0.0, 0.0, 0.0);
  InsertScan(sensor, WallScan(angle - increment, increment, 3, wall_y), options, &all);
  InsertScan(sensor, WallScan(angle - increment, increment, 3, wall_y, /*dropped=*/1), options,
             &neighbours);
  const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
  double extent = 0.0;
  const MapLimits& l = all.limits();
  for (int j = 0; j < l.height(); ++j) {
    for (int i = 0; i < l.width(); ++i) {
      const CellIndex c(i, j);
      if (!all.IsKnown(c) ||
          all.LogOdds(c) >= (neighbours.IsKnown(c) ? neighbours.LogOdds(c) : 0.0))
        continue;
      extent = std::max(extent, l.CellCenter(c).dot(dir));
    }
  }
  return extent;
}

TEST(ScanInsertionTest, FreeSpaceStopsHitFreeGapShortOfASteepReturn) {
  // Beams at 80-90° to the wall: the grazing gap (one cell / sin) is below
  // hit_free_gap, which rules.
  const ScanInsertionOptions options;
  const double angle = DegToRad(80.0), wall_y = 2.0;
  const double length = wall_y / std::sin(angle);
  EXPECT_THAT(MiddleBeamFreeExtent(options, angle, wall_y), StopsAt(length - options.hit_free_gap));
}

TEST(ScanInsertionTest, AGrazingBeamStopsShortByOneCellOverTheSine) {
  // 10° to the wall: the beam runs within one cell of it for 0.05 / sin(10°)
  // = 0.29 m before its end, so free space stops there, not 0.10 m short.
  const ScanInsertionOptions options;
  const double angle = DegToRad(10.0), wall_y = 1.0;
  const double length = wall_y / std::sin(angle);
  const double gap = options.grazing_free_cells * kRes / std::sin(angle);
  ASSERT_GT(gap, options.hit_free_gap + 2 * kRes);
  EXPECT_THAT(MiddleBeamFreeExtent(options, angle, wall_y), StopsAt(length - gap));

  // Without the grazing rule only hit_free_gap is left.
  ScanInsertionOptions no_grazing = options;
  no_grazing.grazing_free_cells = 0.0;
  EXPECT_THAT(MiddleBeamFreeExtent(no_grazing, angle, wall_y),
              StopsAt(length - options.hit_free_gap));
  // The cap: at 2.5° the gap would be 1.15 m.
  const double shallow = DegToRad(2.5);
  ASSERT_GT(kRes / std::sin(shallow), options.max_free_gap);
  EXPECT_THAT(MiddleBeamFreeExtent(options, shallow, 0.08),
              StopsAt(0.08 / std::sin(shallow) - options.max_free_gap));
}

TEST(ScanInsertionTest, AWallSeenAtGrazingAnglesKeepsItsCells) {
  // A dense scan (0.25°) of the wall y = 1.025 at 8°..20°: with the rule no
  // free space comes within a cell of it, so the wall row gets hits only
  // (counted where the beams on both sides return from it too: x in 3..6.8 m).
  auto wall_row_misses = [](const ScanInsertionOptions& options) {
    OccupancyGrid grid = Grid(SlamOccupancy());
    InsertScan(Pose2(), WallScan(DegToRad(8.0), DegToRad(0.25), 49, 1.025), options, &grid);
    int free = 0, hits = 0;
    const int row = grid.limits().WorldToCell({0.0, 1.025}).y();
    const int i0 = grid.limits().WorldToCell({3.0, 0.0}).x();
    const int i1 = grid.limits().WorldToCell({6.8, 0.0}).x();
    for (int i = i0; i <= i1; ++i) {
      const CellIndex c(i, row);
      free += grid.IsFree(c) ? 1 : 0;
      hits += grid.IsObstacle(c) ? 1 : 0;
    }
    EXPECT_GT(hits, 20);
    return free;
  };
  EXPECT_EQ(wall_row_misses(ScanInsertionOptions{}), 0);
  ScanInsertionOptions no_grazing;
  no_grazing.grazing_free_cells = 0.0;
  EXPECT_GT(wall_row_misses(no_grazing), 0);  // What the rule prevents.
}

TEST(ScanInsertionTest, PlainModelClearsUpToTheHitAndMaxRangeBeamsOnlyClear) {
  ScanInsertionOptions plain;
  plain.hit_free_gap = 0.0;
  plain.grazing_free_cells = 0.0;
  OccupancyGrid grid = Grid(SlamOccupancy());
  LaserScan scan;
  scan.angle_min = 0.0;
  scan.angle_increment = std::numbers::pi / 2;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  scan.ranges = {5.0f, 30.0f};  // A return along +x, no return along +y.
  const Pose2 sensor(0.025, 0.025, 0.0);
  InsertScan(sensor, scan, plain, &grid);
  const MapLimits& l = grid.limits();
  for (double x = 0.1; x < 4.95; x += kRes) EXPECT_TRUE(grid.IsFree(l.WorldToCell({x, 0.025})));
  EXPECT_TRUE(grid.IsObstacle(l.WorldToCell({5.025, 0.025})));
  // The no-return beam clears to clear_range (8 m, beyond this grid's 4 m
  // top, so up to the grown edge) and marks nothing.
  EXPECT_TRUE(grid.IsFree(l.WorldToCell({0.025, 3.9})));
  const int column = l.WorldToCell({0.025, 0.0}).x();
  for (int j = 0; j < l.height(); ++j) EXPECT_FALSE(grid.IsObstacle(CellIndex(column, j)));
}

TEST(ScanInsertionTest, ReturnsBeyondMaxHitRangeOnlyClearToMaxFreeRange) {
  ScanInsertionOptions options;
  options.max_hit_range = 3.0;
  options.max_free_range = 2.0;
  OccupancyGrid grid = Grid(SlamOccupancy());
  LaserScan scan = WallScan(DegToRad(89.0), DegToRad(1.0), 3, 4.0);  // About 4 m up.
  InsertScan(Pose2(0.025, 0.0, 0.0), scan, options, &grid);
  const MapLimits& l = grid.limits();
  EXPECT_TRUE(grid.IsFree(l.WorldToCell({0.025, 1.9})));
  EXPECT_TRUE(grid.IsUnknown(l.WorldToCell({0.025, 2.2})));
  EXPECT_TRUE(grid.IsUnknown(l.WorldToCell({0.025, 4.01})));  // Not a hit.
}

// Net obstacle flips per cell: +1 per became_obstacle, -1 per stopped_being_obstacle.
std::map<std::pair<int, int>, int> NetFlips(const ObstacleChanges& changes) {
  std::map<std::pair<int, int>, int> net;
  for (const CellIndex& c : changes.became_obstacle) ++net[{c.x(), c.y()}];
  for (const CellIndex& c : changes.stopped_being_obstacle) --net[{c.x(), c.y()}];
  std::erase_if(net, [](const auto& kv) { return kv.second == 0; });
  return net;
}

std::map<std::pair<int, int>, int> MaskChange(const Grid2D<uint8_t>& before,
                                              const Grid2D<uint8_t>& after) {
  std::map<std::pair<int, int>, int> change;
  for (int j = 0; j < after.height(); ++j) {
    for (int i = 0; i < after.width(); ++i) {
      const int d = int{after.at(i, j)} - int{before.at(i, j)};
      if (d != 0) change[{i, j}] = d;
    }
  }
  return change;
}

TEST(ScanInsertionTest, ObstacleChangesReportExactlyTheCellsThatFlipped) {
  OccupancyGrid grid = Grid(SlamOccupancy());
  const ScanInsertionOptions options;
  // A wall at y = 2 seen from below: its cells become obstacles.
  ObstacleChanges first;
  Grid2D<uint8_t> before = grid.ObstacleMask();
  InsertScan(Pose2(2.0, 0.0, 0.0), WallScan(DegToRad(45.0), DegToRad(0.5), 181, 2.0), options,
             &grid, &first);
  EXPECT_TRUE(first.stopped_being_obstacle.empty());
  EXPECT_GT(first.became_obstacle.size(), 50u);
  EXPECT_EQ(NetFlips(first), MaskChange(before, grid.ObstacleMask()));

  // The wall is gone: beams from the same place now return from y = 3.5 and
  // clear it, cell by cell.
  ObstacleChanges second;
  before = grid.ObstacleMask();
  for (int k = 0; k < 3; ++k) {
    InsertScan(Pose2(2.0, 0.0, 0.0), WallScan(DegToRad(45.0), DegToRad(0.5), 181, 3.5), options,
               &grid, &second);
  }
  EXPECT_FALSE(second.stopped_being_obstacle.empty());
  EXPECT_EQ(NetFlips(second), MaskChange(before, grid.ObstacleMask()));

  // No sink, same grid updates.
  OccupancyGrid again = Grid(SlamOccupancy());
  InsertScan(Pose2(2.0, 0.0, 0.0), WallScan(DegToRad(45.0), DegToRad(0.5), 181, 2.0), options,
             &again);
  for (int k = 0; k < 3; ++k) {
    InsertScan(Pose2(2.0, 0.0, 0.0), WallScan(DegToRad(45.0), DegToRad(0.5), 181, 3.5), options,
               &again);
  }
  EXPECT_EQ(again.Encode().data(), grid.Encode().data());
}

TEST(ScanInsertionTest, RecordedCellsMoveWithTheGridWhenItGrows) {
  OccupancyGrid grid = Grid(SlamOccupancy());
  const Eigen::Vector2d pending_point(1.025, 1.025);
  ObstacleChanges changes;
  changes.became_obstacle.push_back(grid.limits().WorldToCell(pending_point));
  // A scan far to the lower left grows the grid there: indices shift.
  const MapLimits old = grid.limits();
  ASSERT_TRUE(InsertScan(Pose2(-6.0, -6.0, 0.0), WallScan(DegToRad(45.0), DegToRad(1.0), 10, 1.0),
                         ScanInsertionOptions{}, &grid, &changes));
  ASSERT_NE(GlobalCellOffset(grid.limits()).x(), GlobalCellOffset(old).x());
  const CellIndex moved = changes.became_obstacle.front();
  EXPECT_TRUE((moved == grid.limits().WorldToCell(pending_point)).all());
}

TEST(ScanInsertionTest, DropsInvalidReadingsAndBoundsTheRays) {
  LaserScan scan = WallScan(DegToRad(30.0), DegToRad(10.0), 4, 1.0);
  scan.ranges[1] = 0.05f;  // Below range_min.
  scan.ranges[2] = static_cast<float>(kNaN);
  const ScanRays rays = ComputeScanRays(Pose2(1.0, 0.0, 0.0), scan, ScanInsertionOptions{});
  ASSERT_EQ(rays.rays.size(), 2u);
  EXPECT_TRUE(rays.rays[0].hit);
  EXPECT_NEAR(rays.rays[0].end.y(), 1.0, 1e-6);
  EXPECT_LE(rays.lo.y(), 0.0);
  EXPECT_NEAR(rays.hi.y(), 1.0, 1e-6);
}

}  // namespace
}  // namespace cartomatic::mapping
