#include "robot/sim/sensors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "robot/sim/geometry.h"
#include "robot/sim/test_worlds.h"
#include "robot/sim/world3d_catalogue.h"

namespace cartomatic::sim {
namespace {

// Distance from p along angle a to the border of the box [lo, hi] (p inside).
double RangeInBox(const Eigen::Vector2d& p, double a, const Eigen::Vector2d& lo,
                  const Eigen::Vector2d& hi) {
  const Eigen::Vector2d d(std::cos(a), std::sin(a));
  double t = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2; ++k) {
    if (d[k] > 0) t = std::min(t, (hi[k] - p[k]) / d[k]);
    if (d[k] < 0) t = std::min(t, (lo[k] - p[k]) / d[k]);
  }
  return t;
}

TEST(LidarTest, RectangleRoomRangesWithinNoise) {
  const double res = 0.05;
  const World world(testing::BoxRoom(6.0, 4.0, res));
  const Eigen::Vector2d lo(res, res), hi(res + 6.0, res + 4.0);
  const Pose2 pose(2.0, 1.5, 0.3);
  const LidarOptions options;
  std::mt19937_64 rng(3);
  const LaserScan scan = SimulateLaserScan(world, pose, {}, 0.25, options, rng, Time());
  ASSERT_EQ(scan.ranges.size(), 1081u);
  EXPECT_DOUBLE_EQ(scan.angle_min, -0.75 * std::numbers::pi);
  EXPECT_NEAR(scan.BeamAngle(1080), 0.75 * std::numbers::pi, 1e-12);
  double sum = 0.0, sum2 = 0.0;
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    ASSERT_TRUE(scan.IsReturn(k));
    const double expected =
        RangeInBox(pose.translation(), pose.theta() + scan.BeamAngle(k), lo, hi);
    const double error = scan.ranges[k] - expected;
    EXPECT_NEAR(error, 0.0, 5 * options.near_sigma) << "beam " << k;
    sum += error;
    sum2 += error * error;
  }
  const double n = static_cast<double>(scan.ranges.size());
  EXPECT_NEAR(sum / n, 0.0, 0.002);
  EXPECT_NEAR(std::sqrt(sum2 / n), options.near_sigma, 0.002);
}

// A 6 x 4 m room split at x = 3 m by a wall whose south half is glass, a
// table (0.75 m, cut by the 0.40 m scan plane) and a ball (0.25 m, under it).
World3D GlassAndObjects(const World& world) {
  World3DDescription d = DefaultDescription(world);
  d.materials.push_back(Material{"glass", {170, 200, 205}, Texture::kPlain, 0.1, true, "glass"});
  for (int j = 1; j < 41; ++j) d.cell_material.at(60, j) = 2;
  d.objects.push_back(MakeObject(*FindObjectClass("table"), {1.5, 3.0}, 0.0));
  d.objects.push_back(MakeObject(*FindObjectClass("ball"), {1.5, 1.0}, 0.0));
  auto w = World3D::Create(world, std::move(d));
  CARTO_CHECK(w.ok());
  return std::move(w).value();
}

TEST(LidarTest, SeesTallObjectsNotShortOnes) {
  Grid2D<uint8_t> grid = testing::BoxRoom(6.0, 4.0, 0.05);
  testing::AddVerticalWall(grid, 60);
  const World world(grid);
  const World3D w3 = GlassAndObjects(world);
  LidarOptions options;
  options.near_sigma = 0.0;
  std::mt19937_64 rng(3);
  // Facing +y from (1.5, 0.5): the ball at y = 1.0 is below the scan plane,
  // the table's south edge (y = 2.65) is in it.
  const LaserScan scan = SimulateLaserScan(world, Pose2(1.5, 0.5, 0.5 * std::numbers::pi), {}, 0.25,
                                           options, rng, Time(), &w3);
  EXPECT_NEAR(scan.ranges[540], 2.65 - 0.5, 1e-4);
  // Without the 3D world the far wall (y = 4.05).
  const LaserScan flat = SimulateLaserScan(world, Pose2(1.5, 0.5, 0.5 * std::numbers::pi), {}, 0.25,
                                           options, rng, Time());
  EXPECT_NEAR(flat.ranges[540], 4.05 - 0.5, 1e-4);
}

TEST(LidarTest, GlassPassesWithTheConfiguredProbability) {
  Grid2D<uint8_t> grid = testing::BoxRoom(6.0, 4.0, 0.05);
  testing::AddVerticalWall(grid, 60);
  const World world(grid);
  const World3D w3 = GlassAndObjects(world);
  LidarOptions options;
  options.near_sigma = 0.0;
  options.glass_pass_probability = 0.3;
  std::mt19937_64 rng(3);
  int passed = 0, total = 0;
  for (int k = 0; k < 200; ++k) {
    // Beam 540 faces +x at y = 1.0: glass at x = 3.0, the far wall at 6.05.
    const LaserScan scan =
        SimulateLaserScan(world, Pose2(1.0, 1.0, 0.0), {}, 0.25, options, rng, Time(), &w3);
    ++total;
    if (std::abs(scan.ranges[540] - 5.05) < 1e-3) {
      ++passed;
    } else {
      EXPECT_NEAR(scan.ranges[540], 2.0, 1e-3);
    }
  }
  EXPECT_NEAR(static_cast<double>(passed) / total, 0.3, 0.1);
  // The opaque half of the same wall never lets a beam through.
  options.glass_pass_probability = 1.0;
  const LaserScan opaque =
      SimulateLaserScan(world, Pose2(1.0, 3.7, 0.0), {}, 0.25, options, rng, Time(), &w3);
  EXPECT_NEAR(opaque.ranges[540], 2.0, 1e-3);
}

// Intensities follow remission x cos(incidence) / range² with noise; the
// corrected remission of each material comes back within the noise.
TEST(LidarTest, IntensitiesFollowTheRemissionModel) {
  Grid2D<uint8_t> grid = testing::BoxRoom(6.0, 4.0, 0.05);
  testing::AddVerticalWall(grid, 60);
  const World world(grid);
  const World3D w3 = GlassAndObjects(world);
  LidarOptions options;
  options.near_sigma = 0.0;
  options.glass_pass_probability = 0.0;
  std::mt19937_64 rng(5);
  const Pose2 pose(1.0, 1.0, 0.0);
  const LaserScan scan = SimulateLaserScan(world, pose, {}, 0.25, options, rng, Time(), &w3);
  ASSERT_EQ(scan.intensities.size(), scan.ranges.size());
  // Beam 540: the glass pane, 2 m ahead, on its normal.
  const double glass = options.remission.Remission(scan.intensities[540], scan.ranges[540], 1.0);
  EXPECT_NEAR(glass, 0.1, 0.02);
  // Beams at incidence angles on the south wall (y = 0.05, 0.95 m away,
  // white-ish default wall 0.7): corrected remission within 4 sigma.
  int checked = 0;
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    const double a = pose.theta() + scan.BeamAngle(k);
    if (!(a < -0.3 && a > -2.8) || !scan.IsReturn(k)) continue;  // Towards the south wall.
    const double cos_i = std::abs(std::sin(a));
    const double range = scan.ranges[k];
    if (std::abs(pose.y() + range * std::sin(a) - 0.05) > 0.01) continue;
    if (std::abs(pose.x() + range * std::cos(a) - 3.0) < 0.1) continue;  // The pane's corner.
    const double rho = options.remission.Remission(scan.intensities[k], range, cos_i);
    EXPECT_NEAR(rho, 0.7, 4 * (0.05 * 0.7) + 0.02) << "beam " << k;
    ++checked;
  }
  EXPECT_GT(checked, 100);
  // The random stream of the ranges does not depend on intensities.
  std::mt19937_64 a(9), b(9);
  LidarOptions without = options;
  without.intensities = false;
  const LaserScan with_i = SimulateLaserScan(world, pose, {}, 0.25, options, a, Time(), &w3);
  const LaserScan no_i = SimulateLaserScan(world, pose, {}, 0.25, without, b, Time(), &w3);
  EXPECT_EQ(with_i.ranges, no_i.ranges);
  EXPECT_TRUE(no_i.intensities.empty());
}

TEST(LidarTest, IntensityCodeRoundTripsWithinTwoPercent) {
  for (const double i : {1.0, 3.7, 50.0, 812.0, 4000.0, 15999.0}) {
    EXPECT_NEAR(DecodeIntensity(EncodeIntensity(i)), i, 0.02 * i) << i;
  }
  EXPECT_EQ(EncodeIntensity(0.0), kNoIntensity);
  EXPECT_EQ(EncodeIntensity(std::nan("")), kNoIntensity);
  EXPECT_EQ(DecodeIntensity(kNoIntensity), 0.0f);
}

TEST(LidarTest, OtherRobotsAreVisible) {
  const World world(testing::BoxRoom(6.0, 4.0, 0.05));
  const Pose2 pose(1.0, 2.0, 0.0);
  const std::vector<Pose2> others = {Pose2(3.0, 2.0, 0.0)};
  LidarOptions options;
  options.near_sigma = 0.0;
  std::mt19937_64 rng(3);
  const LaserScan scan = SimulateLaserScan(world, pose, others, 0.25, options, rng, Time());
  const size_t ahead = 540;  // Beam at 0°.
  EXPECT_NEAR(scan.BeamAngle(ahead), 0.0, 1e-12);
  EXPECT_NEAR(scan.ranges[ahead], 2.0 - 0.125, 1e-5);
  // 10° off, the ray passes beside the robot and reaches the far wall.
  EXPECT_GT(scan.ranges[ahead + 40], 4.0);
}

// Issue 17 (speed): the bodies are tested only on the beams of their angular
// extent; every beam still reads what testing every body on every beam gives
// (bodies ahead, beside, near, across the scan's ends and in its blind sector).
TEST(LidarTest, BodiesOnlyOnTheirBeamsReadAsEveryBodyOnEveryBeam) {
  const World world(testing::BoxRoom(6.0, 4.0, 0.05));
  const Pose2 pose(2.5, 2.0, 2.9);
  const double side = 0.4;
  const std::vector<Pose2> others = {Pose2(4.0, 2.2, 0.3),  Pose2(2.5, 2.45, 1.0),
                                     Pose2(1.0, 2.3, -0.7), Pose2(1.2, 1.4, 0.0),
                                     Pose2(3.5, 1.0, 0.5),  Pose2(4.8, 3.5, 0.2)};
  LidarOptions options;
  options.near_sigma = 0.0;
  options.far_sigma = 0.0;
  std::mt19937_64 rng_a(5), rng_b(5);
  const LaserScan walls = SimulateLaserScan(world, pose, {}, side, options, rng_a, Time());
  const LaserScan scan = SimulateLaserScan(world, pose, others, side, options, rng_b, Time());
  ASSERT_EQ(scan.ranges.size(), walls.ranges.size());
  const double start = pose.theta() + options.angle_min;
  int on_bodies = 0;
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    const double a = start + static_cast<double>(k) * options.angle_increment;
    double expected = walls.ranges[k];
    for (const Pose2& body : others) {
      if (const auto t = RaySquareDistance(pose.translation(),
                                           Eigen::Vector2d(std::cos(a), std::sin(a)), body, side)) {
        expected = std::min(expected, *t);
      }
    }
    if (expected < walls.ranges[k]) ++on_bodies;
    const float want = expected < options.range_min ? 0.0f : static_cast<float>(expected);
    ASSERT_EQ(scan.ranges[k], want) << "beam " << k;
  }
  EXPECT_GT(on_bodies, 100);  // The near body alone covers ~50 degrees.
}

TEST(LidarTest, NoReturnReadsRangeMaxAndTooCloseReadsZero) {
  // A 40 m long, 2 m wide hall: along it nothing within 30 m.
  const World world(testing::BoxRoom(40.0, 2.0, 0.1));
  const LidarOptions options;
  std::mt19937_64 rng(3);
  const LaserScan scan =
      SimulateLaserScan(world, Pose2(2.0, 1.0, 0.0), {}, 0.25, options, rng, Time());
  EXPECT_EQ(scan.ranges[540], 30.0f);
  EXPECT_FALSE(scan.IsReturn(540));
  EXPECT_TRUE(scan.IsReturn(0));  // To the right, the wall 1 m away.
  // 5 cm from the west wall: the beam backwards is under range_min.
  const LaserScan close = SimulateLaserScan(world, Pose2(0.15, 1.0, std::numbers::pi / 2), {}, 0.25,
                                            options, rng, Time());
  EXPECT_EQ(close.ranges[1080], 0.0f);  // +135°: towards the wall, 0.05/sin(45°) ~ 0.07 m.
  EXPECT_FALSE(close.IsReturn(1080));
}

TEST(TrackEncodersTest, TicksAndMeasuredSpeed) {
  const EncoderOptions options;
  EXPECT_NEAR(options.ticks_per_metre(), 2048 * 19 / (2 * std::numbers::pi * 0.025), 1e-6);
  TrackEncoders encoders(options);
  const TrackOdometry first = encoders.Read(0.0, 0.0, Time());
  EXPECT_EQ(first.left_ticks, 0);
  const TrackOdometry second = encoders.Read(0.01, -0.005, Time() + std::chrono::milliseconds(20));
  EXPECT_EQ(second.left_ticks, static_cast<int64_t>(std::floor(0.01 * options.ticks_per_metre())));
  EXPECT_NEAR(second.left_speed, 0.5, 1e-3);
  EXPECT_NEAR(second.right_speed, -0.25, 1e-3);
}

TEST(BatteryTest, FullAndEmptyVoltages) {
  EXPECT_DOUBLE_EQ(6 * LiPoCellVoltage(1.0), 25.2);
  EXPECT_NEAR(6 * LiPoCellVoltage(0.0), 19.8, 1e-9);
  for (double soc = 0.0; soc < 1.0; soc += 0.01) {
    EXPECT_LT(LiPoCellVoltage(soc), LiPoCellVoltage(soc + 0.01));
  }
}

// Hours until empty at a constant motor load.
double RunTimeHours(double motor_power) {
  const BatteryOptions options;
  Battery battery(options);
  int seconds = 0;
  while (!battery.empty() && seconds < 10 * 3600) {
    battery.Discharge(motor_power, std::chrono::seconds(1));
    ++seconds;
  }
  return seconds / 3600.0;
}

TEST(BatteryTest, RunTimeAtTypicalLoad) {
  const MiniRexOptions body;
  const BatteryOptions options;
  // Exploring: cruising at 0.3 m/s, a turn in place at 1 rad/s a fifth of the time.
  const double cruise = MotorPower({0.3, 0.3}, {0.0, 0.0}, body, options);
  const double turn = MotorPower({-0.133, 0.133}, {0.0, 0.0}, body, options);
  const double typical = 0.8 * cruise + 0.2 * turn;
  EXPECT_GT(typical, 2.0);
  EXPECT_LT(typical, 15.0);
  const double hours = RunTimeHours(typical);
  EXPECT_GT(hours, 1.5);
  EXPECT_LT(hours, 3.0);
  // Standing still lasts longer, flat out shorter.
  EXPECT_GT(RunTimeHours(0.0), hours);
  EXPECT_LT(RunTimeHours(MotorPower({0.5, 0.5}, {1.0, 1.0}, body, options)), hours);
}

TEST(BatteryTest, VoltageSagsUnderLoadAndReadsWithNoise) {
  Battery battery(BatteryOptions{});
  battery.Discharge(0.0, std::chrono::seconds(1));
  std::mt19937_64 rng(1);
  const BatteryState state = battery.Read(Time(), rng);
  EXPECT_LT(battery.voltage(), 25.2);
  EXPECT_NEAR(state.voltage, battery.voltage(), 0.1);
  EXPECT_NEAR(state.current, 48.0 / battery.voltage(), 0.01);
  EXPECT_LT(state.state_of_charge, 1.0);
}

TEST(SonarTest, NearestEchoPerSensorIncludingRobots) {
  const World world(testing::BoxRoom(6.0, 4.0, 0.05));
  SonarOptions options;
  options.sigma = 0.0;
  std::mt19937_64 rng(1);
  // Facing +x from (2.05, 2.05): the east wall 4 m away (beyond 3 m), west 2 m.
  const std::vector<Pose2> others = {Pose2(2.05, 3.05, 0.0)};  // 1 m to the left.
  const SonarReading r =
      SimulateSonar(world, Pose2(2.05, 2.05, 0.0), others, 0.25, options, rng, Time());
  ASSERT_EQ(r.ranges.size(), 4u);
  EXPECT_EQ(r.ranges[0], 3.0f);                         // Front: no echo.
  EXPECT_NEAR(r.ranges[1], 1.0 - 0.125 - 0.125, 1e-5);  // Left: the other robot.
  EXPECT_NEAR(r.ranges[2], 2.0 - 0.125, 1e-5);          // Rear: the west wall.
  EXPECT_NEAR(r.ranges[3], 2.0 - 0.125, 1e-5);          // Right: the south wall.
}

}  // namespace
}  // namespace cartomatic::sim
