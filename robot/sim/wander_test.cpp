#include "robot/sim/wander.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "robot/sim/building_generator.h"
#include "robot/sim/floor_plan_image.h"
#include "robot/sim/geometry.h"
#include "robot/sim/simulator.h"
#include "robot/sim/test_worlds.h"
#include "shared/testing/test_data.h"

namespace cartomatic::sim {
namespace {

using std::chrono::milliseconds;

LaserScan RingScan(double range, Time stamp = Time()) {
  LaserScan scan;
  scan.stamp = stamp;
  scan.angle_min = -0.75 * std::numbers::pi;
  scan.angle_increment = 0.25 * std::numbers::pi / 180.0;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  scan.ranges.assign(1081, static_cast<float>(range));
  return scan;
}

TEST(WanderControllerTest, DrivesForwardInTheOpenAndTurnsWhenBlocked) {
  WanderController open_space;
  const TrackSpeeds cruise = open_space.Update(RingScan(10.0), false);
  EXPECT_GT(cruise.left + cruise.right, 0.4);

  WanderController boxed;
  LaserScan scan = RingScan(3.0);
  for (size_t k = 500; k <= 580; ++k) scan.ranges[k] = 0.3;  // A wall just ahead.
  const TrackSpeeds turn = boxed.Update(scan, false);
  EXPECT_NEAR(turn.left + turn.right, 0.0, 1e-9);
  EXPECT_NE(turn.left, 0.0);
  EXPECT_EQ(boxed.mode(), WanderController::Mode::kTurn);
}

TEST(WanderControllerTest, BacksUpWhenBumped) {
  WanderController controller;
  const TrackSpeeds back = controller.Update(RingScan(2.0), true);
  EXPECT_LT(back.left, 0.0);
  EXPECT_LT(back.right, 0.0);
  EXPECT_EQ(controller.mode(), WanderController::Mode::kBackUp);
}

// Five wandering robots for two simulated minutes: nobody crosses a wall or
// another robot, everybody keeps moving, together they cover a fair area.
void SoakTest(Grid2D<uint8_t> occupancy, const Eigen::Vector2d* start) {
  SimulatorOptions options;
  options.seed = 11;
  // A 1° LIDAR keeps this test quick; the beam model is tested in sensors_test.
  options.lidar.num_beams = 271;
  options.lidar.angle_increment = DegToRad(1.0);
  Simulator sim(World(std::move(occupancy)), options);
  const auto starts = start ? sim.world().StartArea(5, *start) : sim.world().StartArea(5);
  ASSERT_TRUE(starts.ok()) << starts.status().ToString();
  std::vector<WanderController> controllers;
  for (int r = 0; r < 5; ++r) {
    ASSERT_TRUE(sim.AddRobot((*starts)[r]).ok());
    WanderOptions w;
    w.seed = static_cast<uint64_t>(r) + 1;
    controllers.emplace_back(w);
  }
  const double side = options.body.body_side;
  std::set<std::pair<int, int>> visited;  // 1 m cells.
  std::vector<Eigen::Vector2d> window_start(5);
  for (int r = 0; r < 5; ++r) window_start[r] = sim.TruePose(r).translation();
  std::vector<double> window_max(5, 0.0);
  for (int k = 1; k <= 120 * 40; ++k) {
    sim.Step(milliseconds(25));
    for (SensorEvent& e : sim.TakeAllEvents()) {
      if (const auto* scan = std::get_if<LaserScan>(&e.reading)) {
        const TrackSpeeds cmd = controllers[e.robot].Update(*scan, sim.BumperPressed(e.robot));
        sim.SetTrackCommand(e.robot, cmd.left, cmd.right, scan->stamp);
      }
    }
    for (int r = 0; r < 5; ++r) {
      const Pose2 p = sim.TruePose(r);
      ASSERT_FALSE(sim.world().SquareHitsWall(p, side)) << "robot " << r << " at step " << k;
      for (int q = r + 1; q < 5; ++q) {
        ASSERT_FALSE(SquaresOverlap(p, side, sim.TruePose(q), side)) << r << " and " << q;
      }
      visited.insert({static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y()))});
      window_max[r] = std::max(window_max[r], (p.translation() - window_start[r]).norm());
    }
    if (k % (30 * 40) == 0) {  // Every 30 s, each robot got at least 1 m away.
      for (int r = 0; r < 5; ++r) {
        EXPECT_GT(window_max[r], 1.0) << "robot " << r << " stuck before " << k / 40 << " s";
        window_start[r] = sim.TruePose(r).translation();
        window_max[r] = 0.0;
      }
    }
  }
  for (int r = 0; r < 5; ++r) EXPECT_GT(sim.DistanceTravelled(r), 15.0) << "robot " << r;
  EXPECT_GT(visited.size(), 40u);
  EXPECT_EQ(sim.dropped_events(), 0);
}

TEST(WanderSoakTest, FiveRobotsInAGeneratedBuilding) {
  BuildingOptions building_options;
  building_options.resolution = 0.05;
  Building building = GenerateBuilding(building_options);
  SoakTest(std::move(building.occupancy), &building.start);
}

TEST(WanderSoakTest, FiveRobotsInTheHospitalSection) {
  CARTO_REQUIRE_DATA_FILE(path, "maps/hospital_section.png");
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty());
  SoakTest(OccupancyFromImage(image, 0.04, Eigen::Vector2d::Zero()), nullptr);
}

}  // namespace
}  // namespace cartomatic::sim
