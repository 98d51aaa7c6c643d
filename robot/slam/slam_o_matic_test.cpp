#include "robot/slam/slam_o_matic.h"

#include <gmock/gmock.h>

#include "robot/evaluation/map_accuracy.h"
#include "shared/mapping/mapping_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::slam {
namespace {

using mapping::testing::AddBox;
using mapping::testing::EmptyWorld;
using mapping::testing::PerfectScan;

Grid2D<uint8_t> Office() {
  Grid2D<uint8_t> g = EmptyWorld(20.0, 10.0, 0.05);
  AddBox(g, 6.0, 0.0, 6.1, 4.0);  // Partition walls with doors.
  AddBox(g, 6.0, 5.0, 6.1, 10.0);
  AddBox(g, 13.0, 0.0, 13.1, 4.0);
  AddBox(g, 13.0, 5.0, 13.1, 10.0);
  AddBox(g, 3.0, 7.0, 3.5, 7.5);  // Furniture.
  AddBox(g, 9.0, 2.0, 10.0, 2.3);
  AddBox(g, 16.0, 3.0, 16.4, 3.4);
  return g;
}

TEST(SlamOMaticTest, TracksADriveThroughAnOfficeWithoutOdometry) {
  const Grid2D<uint8_t> walls = Office();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  const Pose2 start(2.0, 4.5, 0.0);
  SlamOMatic slam(SlamOptions{}, start);
  // Drive along y = 4.5 through both doors at 0.5 m/s, scans at 40 Hz, with
  // a slow weave in heading.
  double max_error = 0.0;
  Pose2 truth = start;
  const int n = 1000;  // 25 s, 12.5 m.
  for (int k = 0; k < n; ++k) {
    const double t = k / 40.0;
    truth = Pose2(2.0 + 0.5 * t, 4.5 + 0.3 * std::sin(0.4 * t), 0.2 * std::sin(0.5 * t));
    const SlamUpdate u = slam.AddScan(PerfectScan(caster, truth, t));
    max_error = std::max(max_error, (u.pose.translation() - truth.translation()).norm());
  }
  EXPECT_LT(max_error, 0.05);
  EXPECT_LT((slam.pose().translation() - truth.translation()).norm(), 0.05);
  EXPECT_LT(std::abs(NormalizeAngle(slam.pose().theta() - truth.theta())), DegToRad(1.0));
  // Keyframes: about one per keyframe_distance of the 12.5 m travelled.
  const double travelled = 12.5;
  EXPECT_GE(slam.keyframes(), 0.8 * travelled / SlamOptions{}.keyframe_distance);
  EXPECT_LE(slam.keyframes(), 2.0 * travelled / SlamOptions{}.keyframe_distance + 2);
}

TEST(SlamOMaticTest, MapGrowsAndMatchesTheWorld) {
  const Grid2D<uint8_t> walls = Office();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  SlamOMatic slam(SlamOptions{}, Pose2(2.0, 4.5, 0.0));
  const MapLimits initial = slam.grid().limits();
  for (int k = 0; k < 600; ++k) {
    const double t = k / 40.0;
    slam.AddScan(PerfectScan(caster, Pose2(2.0 + 0.5 * t, 4.5, 0.0), t));
  }
  EXPECT_GT(slam.grid().limits().num_cells(), initial.num_cells());
  // Every mapped obstacle is within one cell of a true wall, and the walls
  // the robot saw are mapped.
  const OccupancyGrid& g = slam.grid();
  const evaluation::MapAccuracy accuracy =
      evaluation::CompareWithFloorPlan(g.ObstacleMask(), g.FreeMask(), walls);
  const int64_t obstacles = accuracy.mapped_obstacles;
  EXPECT_GT(obstacles, 500);
  EXPECT_GE(accuracy.precision(), 0.98);
  EXPECT_GE(accuracy.recall(), 0.90);
  // The distance map agrees with the grid it was stamped from.
  const DistanceMap exact = DistanceMap::ComputeExact(g.ObstacleMask(), 0.3);
  for (size_t k = 0; k < exact.distances().data().size(); ++k) {
    ASSERT_NEAR(slam.distance_map().distances().data()[k], exact.distances().data()[k], 1e-5);
  }
}

// Mapped cells of a corridor's walls after the first scan, taken from the
// middle of a 24 m corridor of one-cell walls: most beams meet the walls at a
// grazing angle, and their misses cross wall cells that nearer beams hit.
int64_t CorridorWallCellsAfterOneScan(const SlamOptions& options) {
  const Grid2D<uint8_t> walls = EmptyWorld(24.0, 2.0, 0.05);
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  SlamOMatic slam(options, Pose2(12.0, 1.0, 0.0));
  slam.AddScan(PerfectScan(caster, Pose2(12.0, 1.0, 0.0), 0.0, 1081));
  const OccupancyGrid& g = slam.grid();
  return evaluation::CompareWithFloorPlan(g.ObstacleMask(), g.FreeMask(), walls).near_wall;
}

TEST(SlamOMaticTest, FreeGapsKeepWallsThatGrazingBeamsErode) {
  SlamOptions no_gaps;
  no_gaps.insertion.hit_free_gap = 0.0;
  no_gaps.insertion.grazing_free_cells = 0.0;
  const int64_t eroded = CorridorWallCellsAfterOneScan(no_gaps);
  const int64_t kept = CorridorWallCellsAfterOneScan(SlamOptions{});
  std::printf("corridor wall cells mapped: without gaps %lld, with %lld\n",
              static_cast<long long>(eroded), static_cast<long long>(kept));
  EXPECT_GT(kept, eroded);
}

// Scans 2 s apart, moving up to 1.2 m and turning up to 77° between them,
// no odometry: the constant-velocity prediction is useless (the turns change
// sign) and Nelder–Mead from it loses the office; the recovery's search
// follows it.
double MaxErrorOfSparseDrive(const SlamOptions& options, int* searched) {
  const Grid2D<uint8_t> walls = Office();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  const std::vector<Pose2> route = {{2.0, 4.5, 0.00},   {3.1, 4.2, 1.33},   {4.0, 4.6, 0.00},
                                    {5.1, 4.4, -1.23},  {6.0, 4.5, 0.10},   {7.1, 4.6, 1.14},
                                    {8.2, 4.4, -0.19},  {9.3, 4.7, 1.04},   {10.4, 4.4, -0.28},
                                    {11.5, 4.5, 0.95},  {12.6, 4.6, -0.38}, {13.6, 4.4, 0.85},
                                    {14.7, 4.5, -0.38}, {15.5, 5.0, 0.95},  {16.3, 6.0, 0.19}};
  SlamOMatic slam(options, route[0]);
  double max_error = 0.0;
  *searched = 0;
  for (size_t k = 0; k < route.size(); ++k) {
    const SlamUpdate u = slam.AddScan(PerfectScan(caster, route[k], 2.0 * k));
    EXPECT_EQ(u.recovery.unreliable_prediction, k > 0) << "scan " << k;
    *searched += u.recovery.searched;
    max_error = std::max(max_error, (u.pose.translation() - route[k].translation()).norm());
  }
  return max_error;
}

TEST(SlamOMaticTest, RecoveryFollowsScansFarApartWithoutOdometry) {
  int searched = 0;
  const double with = MaxErrorOfSparseDrive(SlamOptions{}, &searched);
  EXPECT_LT(with, 0.06);
  EXPECT_EQ(searched, 14);
  SlamOptions off;
  off.recovery.enabled = false;
  const double without = MaxErrorOfSparseDrive(off, &searched);
  std::printf("sparse drive: max error %.3f m with recovery, %.3f m without\n", with, without);
  EXPECT_GT(without, 0.5);
  EXPECT_EQ(searched, 0);
}

TEST(SlamOMaticTest, DenseScansDoNotSearch) {
  const Grid2D<uint8_t> walls = Office();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  SlamOMatic slam(SlamOptions{}, Pose2(2.0, 4.5, 0.0));
  int searched = 0;
  for (int k = 0; k < 200; ++k) {
    const double t = k / 40.0;
    const SlamUpdate u = slam.AddScan(PerfectScan(caster, Pose2(2.0 + 0.5 * t, 4.5, 0.0), t));
    searched += u.recovery.searched;
    EXPECT_FALSE(u.recovery.unreliable_prediction);
  }
  EXPECT_EQ(searched, 0);  // Good local matches at 40 Hz: the front end stays the paper's.
}

// Open space (issue 13): the walls are 20 m away, beyond max_match_range, and
// the wheels over-report every turn by a third (the tracks skid: the
// simulator's skid factor 0.75). Matching the far returns holds the heading;
// the near ones alone leave the wheels' heading, 30 degrees off after a turn.
double HeadingErrorAfterTurningInTheOpen(int open_space_points, bool* open_space) {
  const Grid2D<uint8_t> walls = EmptyWorld(40.0, 40.0, 0.05);
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  SlamOptions options;
  options.open_space_points = open_space_points;
  const Pose2 start(20.0, 20.0, 0.0);
  SlamOMatic slam(options, start);
  Pose2 truth = start;
  *open_space = false;
  for (int k = 0; k < 160; ++k) {  // 4 s turning at 0.5 rad/s (2 rad), then 2 m ahead.
    const double t = k / 40.0;
    const double turn = std::min(t, 4.0) * 0.5;
    const double ahead = std::max(0.0, t - 4.0) * 0.5;
    truth = Pose2(20.0 + ahead * std::cos(turn), 20.0 + ahead * std::sin(turn), turn);
    const Pose2 wheels(truth.x(), truth.y(), turn * 4.0 / 3.0);
    const SlamUpdate u = slam.AddScan(PerfectScan(caster, truth, t), wheels);
    *open_space = *open_space || u.open_space;
  }
  return std::abs(NormalizeAngle(slam.pose().theta() - truth.theta()));
}

TEST(SlamOMaticTest, InTheOpenTheFarWallsHoldTheHeadingAgainstSkiddingWheels) {
  bool open_space = false;
  EXPECT_LT(HeadingErrorAfterTurningInTheOpen(100, &open_space), DegToRad(1.0));
  EXPECT_TRUE(open_space);
  EXPECT_GT(HeadingErrorAfterTurningInTheOpen(0, &open_space), DegToRad(20.0));
  EXPECT_FALSE(open_space);
}

}  // namespace
}  // namespace cartomatic::slam
