// Slam-O-matic on the simulator: one MiniRex wanders through a floor plan with
// the simulated UTM-30LX (noise included) and SLAM runs on its scans alone, as
// on the robot (odometry-free). The estimate starts at the known start pose
// (the contest start area), so the trajectory error is absolute.
//
// The short drive here guards against regressions in CI; the 5-minute drive of
// issue 3 is a benchmark (docs/benchmarks.md).
#include <gmock/gmock.h>

#include <cmath>
#include <variant>

#include "robot/evaluation/map_accuracy.h"
#include "robot/sim/simulator.h"
#include "robot/sim/wander.h"
#include "robot/slam/slam_o_matic.h"
#include "shared/io/ros_map.h"
#include "shared/testing/test_data.h"

namespace cartomatic {
namespace {

struct DriveResult {
  double ate_rmse = 0.0;      // m, over every scan.
  double max_error = 0.0;     // m.
  double distance = 0.0;      // m driven.
  double wall_precision = 0;  // Mapped obstacle cells within one cell of a true wall.
  double wall_recall = 0;     // Seen wall cells within one cell of a mapped obstacle.
  int scans = 0;
};

DriveResult Drive(Grid2D<uint8_t> occupancy, const Eigen::Vector2d& near, double seconds,
                  uint64_t seed) {
  sim::World world(std::move(occupancy));
  const Grid2D<uint8_t> walls = sim::WallMask(world.occupancy());
  const Pose2 start = world.StartArea(1, near).value().front();
  sim::SimulatorOptions options;
  options.seed = seed;
  sim::Simulator sim(std::move(world), options);
  const int robot = sim.AddRobot(start).value();
  sim::WanderOptions wander_options;
  wander_options.seed = seed;
  sim::WanderController wander(wander_options);
  slam::SlamOMatic slam(slam::SlamOptions{}, start);

  DriveResult r;
  double sum_sq = 0.0;
  while (ToSeconds(sim.now()) < seconds) {
    sim.Step(std::chrono::milliseconds(25));
    for (const sim::SensorEvent& e : sim.TakeEvents(robot)) {
      const auto* scan = std::get_if<LaserScan>(&e.reading);
      if (!scan) continue;
      // The scan is stamped at the end of its step; the pose now is its pose
      // to within one 5 ms physics step.
      const slam::SlamUpdate u = slam.AddScan(*scan);
      const double err = (u.pose.translation() - sim.TruePose(robot).translation()).norm();
      sum_sq += err * err;
      r.max_error = std::max(r.max_error, err);
      ++r.scans;
      const sim::TrackSpeeds cmd = wander.Update(*scan, sim.BumperPressed(robot));
      sim.SetTrackCommand(robot, cmd.left, cmd.right, sim.now());
    }
  }
  r.ate_rmse = std::sqrt(sum_sq / std::max(1, r.scans));
  r.distance = sim.DistanceTravelled(robot);
  const evaluation::MapAccuracy accuracy =
      evaluation::CompareWithFloorPlan(slam.grid().ObstacleMask(), slam.grid().FreeMask(), walls);
  r.wall_precision = accuracy.precision();
  r.wall_recall = accuracy.recall();
  return r;
}

// hospital_section: rooms with furniture, where Eq. 1 is well constrained. (A
// generated building's long uniform corridor is not: there the estimate slips
// along the corridor axis, see docs/slam.md.)
TEST(SlamSimDriveTest, HospitalOneMinuteOdometryFree) {
  CARTO_REQUIRE_DATA_FILE(yaml, "maps/hospital_section.yaml");
  Result<io::LoadedMap> map = io::LoadRosMap(yaml);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  const Eigen::Vector2d near = sim::World(Grid2D<uint8_t>(map->occupancy)).MostClearPoint();
  const DriveResult r = Drive(std::move(map->occupancy), near, 60.0, 7);
  std::printf(
      "hospital drive: %.1f m, %d scans, ATE RMSE %.4f m, max %.4f m, walls: precision %.3f "
      "recall %.3f\n",
      r.distance, r.scans, r.ate_rmse, r.max_error, r.wall_precision, r.wall_recall);
  ASSERT_GT(r.distance, 5.0) << "the robot hardly moved; the test proves nothing";
  EXPECT_EQ(r.scans, 2400);  // 40 Hz for 60 s: a pose for every scan.
  // Targets (issue 3, 5-minute drive): ATE <= 0.03 m, walls >= 95 %. Measured
  // here: ATE 0.016 m, precision 1.00; CI allows a little more.
  EXPECT_LT(r.ate_rmse, 0.035);
  EXPECT_LT(r.max_error, 0.08);
  EXPECT_GT(r.wall_precision, 0.88);
  EXPECT_GT(r.wall_recall, 0.80);  // Measured 0.86; the target is 0.95 (docs/slam.md).
}

}  // namespace
}  // namespace cartomatic
