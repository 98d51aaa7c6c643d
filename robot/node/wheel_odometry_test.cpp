#include "robot/node/wheel_odometry.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>

namespace cartomatic::node {
namespace {

TrackOdometry Reading(double t, double left, double right) {
  TrackOdometry r;
  r.stamp = TimeFromSeconds(t);
  r.left_speed = left;
  r.right_speed = right;
  return r;
}

TEST(WheelOdometryTest, NothingBeforeTheFirstReading) {
  WheelOdometry odometry;
  EXPECT_FALSE(odometry.At(TimeFromSeconds(1.0)).has_value());
  odometry.Add(Reading(1.0, 0.0, 0.0));
  EXPECT_FALSE(odometry.At(TimeFromSeconds(0.5)).has_value());
  EXPECT_TRUE(odometry.At(TimeFromSeconds(1.05)).has_value());
  EXPECT_FALSE(odometry.At(TimeFromSeconds(1.5)).has_value()) << "beyond max_extrapolation";
}

TEST(WheelOdometryTest, StraightLineAndInterpolation) {
  WheelOdometry odometry;
  for (int k = 0; k <= 50; ++k) odometry.Add(Reading(k * 0.02, 0.4, 0.4));
  const Pose2 end = odometry.At(TimeFromSeconds(1.0)).value();
  EXPECT_NEAR(end.x(), 0.4, 1e-9);
  EXPECT_NEAR(end.y(), 0.0, 1e-9);
  const Pose2 mid = odometry.At(TimeFromSeconds(0.51)).value();
  EXPECT_NEAR(mid.x(), 0.204, 1e-9);
  const Pose2 ahead = odometry.At(TimeFromSeconds(1.05)).value();
  EXPECT_NEAR(ahead.x(), 0.42, 1e-9);
  EXPECT_NEAR(odometry.Speeds(TimeFromSeconds(1.01)).value().x(), 0.4, 1e-12);
  EXPECT_FALSE(odometry.Speeds(TimeFromSeconds(2.0)).has_value()) << "stale";
}

TEST(WheelOdometryTest, TurnInPlaceAndArc) {
  WheelOdometryOptions options;
  options.track_separation = 0.2;
  WheelOdometry odometry(options);
  // Tracks at -0.1 / +0.1 m/s: 1 rad/s in place for pi/2 s.
  const int steps = 100;
  const double dt = std::numbers::pi / 2 / steps;
  for (int k = 0; k <= steps; ++k) odometry.Add(Reading(k * dt, -0.1, 0.1));
  const Pose2 turned = odometry.At(TimeFromSeconds(steps * dt)).value();
  EXPECT_NEAR(turned.theta(), std::numbers::pi / 2, 1e-5);  // Stamps are whole microseconds.
  EXPECT_NEAR(turned.translation().norm(), 0.0, 1e-9);
  // Then a quarter circle of radius 1 m at 0.5 rad/s (tracks 0.45 / 0.55 m/s).
  const double t0 = steps * dt;
  const int arc_steps = 1000;
  const double arc_dt = std::numbers::pi / arc_steps;  // pi s at 0.5 rad/s = 90°.
  for (int k = 1; k <= arc_steps; ++k) odometry.Add(Reading(t0 + k * arc_dt, 0.45, 0.55));
  const Pose2 arc = odometry.At(TimeFromSeconds(t0 + arc_steps * arc_dt)).value();
  EXPECT_NEAR(arc.x(), -1.0, 1e-5);
  EXPECT_NEAR(arc.y(), 1.0, 1e-5);
  EXPECT_NEAR(std::abs(arc.theta()), std::numbers::pi, 1e-5);
}

TEST(WheelOdometryTest, AClockRestartKeepsThePose) {
  WheelOdometry odometry;
  for (int k = 0; k <= 50; ++k) odometry.Add(Reading(10.0 + k * 0.02, 0.5, 0.5));
  const Pose2 before = odometry.At(TimeFromSeconds(11.0)).value();
  odometry.Add(Reading(0.0, 0.5, 0.5));  // The simulator restarted.
  const Pose2 after = odometry.At(TimeFromSeconds(0.0)).value();
  EXPECT_NEAR((after.translation() - before.translation()).norm(), 0.0, 1e-9);
  odometry.Add(Reading(0.02, 0.5, 0.5));
  EXPECT_NEAR(odometry.At(TimeFromSeconds(0.02)).value().x(), before.x() + 0.01, 1e-9);
}

}  // namespace
}  // namespace cartomatic::node
