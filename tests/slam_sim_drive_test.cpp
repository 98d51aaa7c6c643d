// Slam-O-matic on the simulator: one MiniRex drives a route through a floor
// plan with the simulated UTM-30LX (noise included) and SLAM runs on its scans
// alone, as on the robot (odometry-free). The estimate starts at the known
// start pose (the contest start area), so the trajectory error is absolute.
//
// The short drive here guards against regressions in CI; the 5-minute drives
// of issue 3 are tests/bench/slam_drive_bench (docs/benchmarks.md), on the
// same route (tests/bench/slam_drive.h).
#include <gmock/gmock.h>

#include <cstdio>

#include "shared/io/ros_map.h"
#include "shared/testing/test_data.h"
#include "tests/bench/slam_drive.h"

namespace cartomatic {
namespace {

// hospital_section: rooms with furniture off a long corridor. (A generated
// building's long uniform corridor is not well constrained: there the
// estimate slips along the corridor axis, see docs/slam.md.)
TEST(SlamSimDriveTest, HospitalRouteOdometryFree) {
  CARTO_REQUIRE_DATA_FILE(yaml, "maps/hospital_section.yaml");
  Result<io::LoadedMap> map = io::LoadRosMap(yaml);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  testing::SlamDriveOptions options;
  options.seconds = 90.0;
  options.seed = 7;
  const testing::SlamDriveResult r = testing::RunSlamDrive(std::move(map->occupancy), options);
  std::printf(
      "hospital route: %.1f m, %d scans, ATE RMSE %.4f m, max %.4f m, walls: precision %.3f "
      "recall %.3f\n",
      r.distance, r.scans, r.ate_rmse, r.max_error, r.walls.precision(), r.walls.recall());
  ASSERT_GT(r.distance, 20.0) << "the robot hardly moved; the test proves nothing";
  EXPECT_EQ(r.scans, 3600);  // 40 Hz for 90 s: a pose for every scan.
  // Targets (issue 3, 5-minute drive): ATE <= 0.03 m, walls >= 95 %. CI
  // allows a little more than measured (see docs/slam.md).
  EXPECT_LT(r.ate_rmse, 0.035);
  EXPECT_LT(r.max_error, 0.08);
  EXPECT_GT(r.walls.precision(), 0.95);
  EXPECT_GT(r.walls.recall(), 0.82);
}

}  // namespace
}  // namespace cartomatic
