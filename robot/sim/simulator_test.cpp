#include "robot/sim/simulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "robot/sim/building_generator.h"
#include "robot/sim/geometry.h"
#include "robot/sim/real_time_pacer.h"
#include "robot/sim/test_worlds.h"
#include "robot/sim/wander.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/testing/matchers.h"

namespace cartomatic::sim {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using std::chrono::milliseconds;

template <typename T>
int Count(const std::vector<SensorEvent>& events) {
  int n = 0;
  for (const SensorEvent& e : events) n += std::holds_alternative<T>(e.reading) ? 1 : 0;
  return n;
}

Simulator RoomSimulator(const SimulatorOptions& options = {}) {
  return Simulator(World(testing::BoxRoom(6.0, 4.0, 0.05)), options);
}

TEST(SimulatorTest, EachSensorAtItsOwnRate) {
  Simulator sim = RoomSimulator();
  ASSERT_THAT(sim.AddRobot(Pose2(2.0, 2.0, 0.0)), IsOk());
  sim.Step(std::chrono::seconds(1));
  EXPECT_EQ(sim.now(), Time() + std::chrono::seconds(1));
  const std::vector<SensorEvent> events = sim.TakeEvents(0);
  EXPECT_EQ(Count<LaserScan>(events), 40);
  EXPECT_EQ(Count<TrackOdometry>(events), 50);
  EXPECT_EQ(Count<SonarReading>(events), 10);
  EXPECT_EQ(Count<BatteryState>(events), 1);
  EXPECT_TRUE(sim.TakeEvents(0).empty());  // Drained.
  for (size_t k = 1; k < events.size(); ++k) EXPECT_LE(events[k - 1].stamp(), events[k].stamp());
}

TEST(SimulatorTest, KinectFramesAtTheirRateFromTheTrueMountOnlyWhenEnabled) {
  SimulatorOptions options;
  options.kinect_enabled = true;
  options.kinect.width = 80;
  options.kinect.height = 60;
  options.kinect.noise = false;
  options.kinect_period = milliseconds(250);
  World world(testing::BoxRoom(6.0, 4.0, 0.05));
  auto w3 = World3D::Create(world, DefaultDescription(world));
  ASSERT_THAT(w3.status(), IsOk());
  auto world3d = std::make_shared<const World3D>(std::move(w3).value());
  Simulator sim(std::move(world), options);
  sim.AttachWorld3D(world3d);
  ASSERT_THAT(sim.AddRobot(Pose2(2.0, 2.0, 0.0)), IsOk());
  ASSERT_THAT(sim.AddRobot(Pose2(4.0, 2.0, std::numbers::pi)), IsOk());
  const Eigen::Isometry3d tilted = CameraInRobot(0.08, 0.0, 0.45, 0.0, -0.1, 0.0);
  sim.SetCameraMount(1, tilted);
  EXPECT_TRUE(sim.TrueCameraMount(1).isApprox(tilted));
  sim.Step(std::chrono::seconds(1));
  const std::vector<SensorEvent> events = sim.TakeEvents(0);
  EXPECT_EQ(Count<RgbdFrame>(events), 4);
  EXPECT_EQ(Count<LaserScan>(events), 40);  // The other sensors keep their rates.
  // Robot 1's frame is the render from its true pose and mount.
  for (const SensorEvent& e : sim.TakeEvents(1)) {
    if (const auto* f = std::get_if<RgbdFrame>(&e.reading)) {
      const RgbdFrame expected =
          RenderRgbd(*world3d, sim.TruePose(1), tilted, options.kinect, nullptr, f->stamp);
      EXPECT_EQ(f->depth_mm, expected.depth_mm);
    }
  }
  // Off by default: no frames.
  Simulator plain = RoomSimulator();
  ASSERT_THAT(plain.AddRobot(Pose2(2.0, 2.0, 0.0)), IsOk());
  plain.AttachWorld3D(world3d);
  plain.Step(std::chrono::seconds(1));
  EXPECT_EQ(Count<RgbdFrame>(plain.TakeEvents(0)), 0);
}

TEST(SimulatorTest, OddStepSizesCarryTheRemainder) {
  Simulator sim = RoomSimulator();
  ASSERT_THAT(sim.AddRobot(Pose2(2.0, 2.0, 0.0)), IsOk());
  for (int k = 0; k < 1000; ++k) sim.Step(std::chrono::microseconds(1000));
  EXPECT_EQ(sim.now(), Time() + std::chrono::seconds(1));
  EXPECT_EQ(Count<LaserScan>(sim.TakeAllEvents()), 40);
  sim.Step(milliseconds(7));
  EXPECT_EQ(sim.now(), Time() + milliseconds(1005));
  sim.Step(milliseconds(3));
  EXPECT_EQ(sim.now(), Time() + milliseconds(1010));
}

TEST(SimulatorTest, AddRobotRejectsOverlaps) {
  Simulator sim = RoomSimulator();
  EXPECT_THAT(sim.AddRobot(Pose2(2.0, 2.0, 0.0)), IsOk());
  EXPECT_THAT(sim.AddRobot(Pose2(2.2, 2.0, 0.0)),
              StatusIs(StatusCode::kFailedPrecondition, ::testing::HasSubstr("robot 1")));
  EXPECT_THAT(sim.AddRobot(Pose2(0.1, 2.0, 0.0)),
              StatusIs(StatusCode::kFailedPrecondition, ::testing::_));
  const Result<int> second = sim.AddRobot(Pose2(3.0, 2.0, 0.0));
  ASSERT_THAT(second, IsOk());
  EXPECT_EQ(*second, 1);
}

TEST(SimulatorTest, KidnapMovesTheBodyAtItsTimeWithoutTheEncodersSeeingIt) {
  Simulator sim = RoomSimulator();
  ASSERT_THAT(sim.AddRobot(Pose2(2.0, 2.0, 0.0)), IsOk());
  ASSERT_THAT(sim.AddRobot(Pose2(4.5, 2.0, 0.0)), IsOk());
  EXPECT_THAT(sim.ScheduleKidnap(0, Time() + milliseconds(500), Pose2(0.1, 1.0, 0.0)),
              StatusIs(StatusCode::kFailedPrecondition, ::testing::HasSubstr("wall")));
  ASSERT_THAT(sim.ScheduleKidnap(0, Time() + milliseconds(500), Pose2(4.0, 3.0, 1.5)), IsOk());
  ASSERT_THAT(sim.ScheduleKidnap(1, Time() + milliseconds(600), Pose2(4.1, 3.0, 0.0)), IsOk());
  sim.Step(milliseconds(495));
  EXPECT_EQ(sim.TruePose(0).translation(), Eigen::Vector2d(2.0, 2.0));
  sim.Step(milliseconds(10));
  EXPECT_EQ(sim.TruePose(0).translation(), Eigen::Vector2d(4.0, 3.0));
  EXPECT_DOUBLE_EQ(sim.TruePose(0).theta(), 1.5);
  sim.Step(milliseconds(200));  // Robot 1's target is now under robot 0: skipped.
  EXPECT_EQ(sim.TruePose(1).translation(), Eigen::Vector2d(4.5, 2.0));
  EXPECT_EQ(sim.kidnaps_done(), 1);
  EXPECT_EQ(sim.kidnaps_skipped(), 1);
  // The encoders count track travel only: nothing moved them.
  int64_t ticks = 0;
  for (const SensorEvent& e : sim.TakeEvents(0)) {
    if (const auto* o = std::get_if<TrackOdometry>(&e.reading)) {
      ticks += std::abs(o->left_ticks) + std::abs(o->right_ticks);
    }
  }
  EXPECT_EQ(ticks, 0);
}

TEST(SimulatorTest, WatchdogStopsTheRobotWhenCommandsStop) {
  Simulator sim = RoomSimulator();
  ASSERT_THAT(sim.AddRobot(Pose2(1.0, 2.0, 0.0)), IsOk());
  // Commands at 20 Hz for 1 s: the robot drives.
  for (int k = 0; k < 20; ++k) {
    sim.SetTrackCommand(0, 0.4, 0.4, sim.now());
    sim.Step(milliseconds(50));
  }
  EXPECT_NEAR(sim.ActualTrackSpeeds(0).left, 0.4, 1e-9);
  // Then silence: full speed until the deadline, then a ramp down at 1 m/s².
  sim.Step(milliseconds(150));
  EXPECT_NEAR(sim.ActualTrackSpeeds(0).left, 0.4, 1e-9);
  sim.Step(milliseconds(100 + 400 + 10));
  EXPECT_EQ(sim.ActualTrackSpeeds(0).left, 0.0);
  const Pose2 stopped = sim.TruePose(0);
  sim.Step(std::chrono::seconds(1));
  EXPECT_EQ(sim.TruePose(0).translation(), stopped.translation());
}

TEST(SimulatorTest, FullSpeedIntoOnePixelWallsNeverCrosses) {
  const double res = 0.04;
  Grid2D<uint8_t> grid = testing::BoxRoom(6.0, 6.0, res);
  testing::AddVerticalWall(grid, 75);         // x in [3.0, 3.04).
  testing::AddDiagonalWall(grid, 5, 85, 70);  // Staircase through (0.2, 3.4) .. (3.0, 6.2).
  Simulator sim(World(std::move(grid)));
  // Robot 0 heads east at the straight wall, robot 1 north-east... at the
  // diagonal: from below it, heading at 100° (steep approach).
  ASSERT_THAT(sim.AddRobot(Pose2(1.5, 1.0, 0.0)), IsOk());
  ASSERT_THAT(sim.AddRobot(Pose2(1.5, 3.0, DegToRad(100))), IsOk());
  ASSERT_THAT(sim.AddRobot(Pose2(2.0, 2.0, DegToRad(30))), IsOk());
  for (int k = 0; k < 200; ++k) {
    for (int r = 0; r < 3; ++r) sim.SetTrackCommand(r, 0.5, 0.5, sim.now());
    sim.Step(milliseconds(25));
    // The staircase is the line y = x + 3.2; robot 1 stays below it.
    ASSERT_LT(sim.TruePose(0).x(), 3.0);
    ASSERT_LT(sim.TruePose(1).y() - sim.TruePose(1).x(), 3.2);
    ASSERT_LT(sim.TruePose(2).x(), 3.0);
    for (int r = 0; r < 3; ++r) {
      ASSERT_FALSE(sim.world().SquareHitsWall(sim.TruePose(r), 0.25)) << "robot " << r;
    }
  }
  for (int r = 0; r < 3; ++r) EXPECT_TRUE(sim.BumperPressed(r)) << "robot " << r;
  EXPECT_NEAR(sim.TruePose(0).x() + 0.125, 3.0, 0.01);
  const std::vector<SensorEvent> events = sim.TakeEvents(0);
  ASSERT_GE(Count<BumperEvent>(events), 1);
}

TEST(SimulatorTest, RobotsStopAtEachOther) {
  Simulator sim = RoomSimulator();
  ASSERT_THAT(sim.AddRobot(Pose2(1.0, 2.0, 0.0)), IsOk());
  ASSERT_THAT(sim.AddRobot(Pose2(2.5, 2.0, DegToRad(40))), IsOk());  // Parked, turned.
  for (int k = 0; k < 200; ++k) {
    sim.SetTrackCommand(0, 0.5, 0.5, sim.now());
    sim.Step(milliseconds(25));
    ASSERT_FALSE(SquaresOverlap(sim.TruePose(0), 0.25, sim.TruePose(1), 0.25));
  }
  EXPECT_TRUE(sim.BumperPressed(0));
  EXPECT_GT(sim.TruePose(0).x(), 2.0);
  EXPECT_EQ(sim.TruePose(1).translation(), Eigen::Vector2d(2.5, 2.0));
}

TEST(SimulatorTest, EncodersFollowTheTracksNotTheGround) {
  Simulator sim = RoomSimulator();
  ASSERT_THAT(sim.AddRobot(Pose2(0.5, 2.0, 0.0)), IsOk());
  for (int k = 0; k < 200; ++k) {
    sim.SetTrackCommand(0, 0.4, 0.4, sim.now());
    sim.Step(milliseconds(50));
    if (sim.TruePose(0).x() > 4.5) break;
  }
  const std::vector<SensorEvent> events = sim.TakeEvents(0);
  const TrackOdometry* last = nullptr;
  for (const SensorEvent& e : events) {
    if (const auto* o = std::get_if<TrackOdometry>(&e.reading)) last = o;
  }
  ASSERT_NE(last, nullptr);
  const double k = sim.options().encoders.ticks_per_metre();
  const double odometry = 0.5 * (last->left_ticks + last->right_ticks) / k;
  const double truth = sim.DistanceTravelled(0);
  EXPECT_GT(truth, 3.0);
  EXPECT_NE(odometry, truth);                // Slip.
  EXPECT_NEAR(odometry / truth, 1.0, 0.06);  // A few percent.
}

// Runs `robots` wandering robots on a generated building for `seconds` and
// returns every event and the final poses.
struct WanderRecord {
  std::vector<SensorEvent> events;
  std::vector<Pose2> poses;
};
WanderRecord WanderRun(uint64_t seed, int robots, double seconds) {
  BuildingOptions building_options;
  building_options.resolution = 0.05;
  building_options.rooms = 4;
  building_options.length = 20.0;
  Building building = GenerateBuilding(building_options);
  SimulatorOptions options;
  options.seed = seed;
  Simulator sim(World(std::move(building.occupancy)), options);
  const auto starts = sim.world().StartArea(robots, building.start);
  CARTO_CHECK(starts.ok());
  std::vector<WanderController> controllers;
  for (int r = 0; r < robots; ++r) {
    CARTO_CHECK(sim.AddRobot((*starts)[r]).ok());
    WanderOptions w;
    w.seed = static_cast<uint64_t>(r) + 1;
    controllers.emplace_back(w);
  }
  WanderRecord run;
  const int steps = static_cast<int>(seconds / 0.025);
  for (int k = 0; k < steps; ++k) {
    sim.Step(milliseconds(25));
    for (SensorEvent& e : sim.TakeAllEvents()) {
      if (const auto* scan = std::get_if<LaserScan>(&e.reading)) {
        const TrackSpeeds cmd = controllers[e.robot].Update(*scan, sim.BumperPressed(e.robot));
        sim.SetTrackCommand(e.robot, cmd.left, cmd.right, scan->stamp);
      }
      run.events.push_back(std::move(e));
    }
  }
  for (int r = 0; r < robots; ++r) run.poses.push_back(sim.TruePose(r));
  return run;
}

bool SameEvents(const std::vector<SensorEvent>& a, const std::vector<SensorEvent>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    if (a[k].robot != b[k].robot || a[k].stamp() != b[k].stamp()) return false;
    if (a[k].reading.index() != b[k].reading.index()) return false;
    if (const auto* s = std::get_if<LaserScan>(&a[k].reading)) {
      if (s->ranges != std::get<LaserScan>(b[k].reading).ranges) return false;
    }
    if (const auto* o = std::get_if<TrackOdometry>(&a[k].reading)) {
      const auto& p = std::get<TrackOdometry>(b[k].reading);
      if (o->left_ticks != p.left_ticks || o->right_ticks != p.right_ticks) return false;
    }
    if (const auto* v = std::get_if<BatteryState>(&a[k].reading)) {
      if (v->voltage != std::get<BatteryState>(b[k].reading).voltage) return false;
    }
  }
  return true;
}

TEST(SimulatorTest, SameSeedSameRunDifferentSeedDifferentRun) {
  const WanderRecord a = WanderRun(5, 3, 6.0);
  const WanderRecord b = WanderRun(5, 3, 6.0);
  const WanderRecord c = WanderRun(6, 3, 6.0);
  EXPECT_TRUE(SameEvents(a.events, b.events));
  for (size_t r = 0; r < a.poses.size(); ++r) {
    EXPECT_EQ(a.poses[r].translation(), b.poses[r].translation());
    EXPECT_EQ(a.poses[r].theta(), b.poses[r].theta());
  }
  EXPECT_FALSE(SameEvents(a.events, c.events));
  EXPECT_NE(a.poses[0].translation(), c.poses[0].translation());
}

TEST(RealTimePacerTest, SleepsToKeepTheSpeedFactor) {
  const RealTimePacer pacer(10.0);
  EXPECT_EQ(pacer.WallTarget(std::chrono::seconds(10)), std::chrono::seconds(1));
  EXPECT_EQ(pacer.SleepFor(std::chrono::seconds(10), milliseconds(400)), milliseconds(600));
  EXPECT_EQ(pacer.SleepFor(std::chrono::seconds(10), milliseconds(1500)), Duration::zero());
  EXPECT_EQ(pacer.Lag(std::chrono::seconds(10), milliseconds(1500)), milliseconds(500));
}

}  // namespace
}  // namespace cartomatic::sim
