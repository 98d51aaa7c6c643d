#include "robot/sim/minirex.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "shared/testing/matchers.h"

namespace cartomatic::sim {
namespace {

using ::cartomatic::testing::IsNearly;
using std::chrono::milliseconds;

MiniRexOptions NoSlip() {
  MiniRexOptions o;
  o.slip_sigma = 0.0;
  return o;
}

const CollisionCheck kNothing = [](const Pose2&) { return false; };

// Runs the body for `seconds` in 5 ms steps.
void RunFor(MiniRex& body, double seconds, const CollisionCheck& collides = kNothing) {
  std::mt19937_64 rng(7);
  const int steps = static_cast<int>(std::lround(seconds / 0.005));
  for (int k = 0; k < steps; ++k) body.Step(milliseconds(5), 0.02, collides, rng);
}

TEST(TrackKinematicsTest, StraightAndTurnWithSkid) {
  const MiniRexOptions o;
  const BodyTwist straight = TrackKinematics({0.3, 0.3}, o);
  EXPECT_DOUBLE_EQ(straight.linear, 0.3);
  EXPECT_DOUBLE_EQ(straight.angular, 0.0);
  const BodyTwist spin = TrackKinematics({-0.2, 0.2}, o);
  EXPECT_DOUBLE_EQ(spin.linear, 0.0);
  EXPECT_DOUBLE_EQ(spin.angular, o.skid_factor * 0.4 / o.track_separation);
}

TEST(IntegrateTwistTest, ArcEndsOnTheCircle) {
  // Quarter circle of radius 1 m.
  const Pose2 end =
      IntegrateTwist(Pose2(), BodyTwist{std::numbers::pi / 2, std::numbers::pi / 2}, 1.0);
  EXPECT_THAT(end, IsNearly(Pose2(1.0, 1.0, std::numbers::pi / 2), 1e-9));
}

TEST(MiniRexTest, StraightLineWithAccelerationRamp) {
  MiniRex body(Pose2(1.0, 2.0, 0.0), NoSlip());
  body.SetTarget({0.4, 0.4});
  RunFor(body, 2.0);
  // 0.4 s ramping at 1 m/s² (0.08 m), then 1.6 s at 0.4 m/s (0.64 m).
  EXPECT_THAT(body.pose(), IsNearly(Pose2(1.72, 2.0, 0.0), 1e-6));
  EXPECT_NEAR(body.distance_travelled(), 0.72, 1e-6);
  EXPECT_NEAR(body.left_track_travel(), 0.72, 1e-6);
}

TEST(MiniRexTest, TurnInPlaceKeepsPosition) {
  MiniRex body(Pose2(0.0, 0.0, 0.0), NoSlip());
  body.SetTarget({-0.2, 0.2});
  RunFor(body, 1.0);
  // 0.2 s ramp (mean 0.1 m/s) then 0.8 s at 0.2 m/s: tracks travel 0.18 m, each
  // way; yaw = skid * 2 * 0.18 / B.
  const double yaw = 0.75 * 2 * 0.18 / 0.2;
  EXPECT_THAT(body.pose(), IsNearly(Pose2(0.0, 0.0, yaw), 1e-6));
}

TEST(MiniRexTest, SpeedAndAccelerationLimits) {
  MiniRex body(Pose2(), NoSlip());
  body.SetTarget({5.0, -5.0});
  EXPECT_EQ(body.target(), (TrackSpeeds{0.5, -0.5}));
  RunFor(body, 0.1);
  EXPECT_NEAR(body.track_speeds().left, 0.1, 1e-9);
  EXPECT_NEAR(body.track_speeds().right, -0.1, 1e-9);
  RunFor(body, 1.0);
  EXPECT_NEAR(body.track_speeds().left, 0.5, 1e-9);
  EXPECT_NEAR(body.track_speeds().right, -0.5, 1e-9);
}

TEST(MiniRexTest, SlipMakesTheGroundDisagreeWithTheTracks) {
  MiniRex body(Pose2(), MiniRexOptions{});
  body.SetTarget({0.4, 0.4});
  RunFor(body, 5.0);
  const double tracks = 0.5 * (body.left_track_travel() + body.right_track_travel());
  EXPECT_NE(body.distance_travelled(), tracks);
  EXPECT_NEAR(body.distance_travelled() / tracks, 1.0, 0.1);
  EXPECT_NE(body.pose().theta(), 0.0);  // Unequal slip turns the robot a little.
}

TEST(MiniRexTest, BlockedMotionDoesNotMoveAndPressesTheBumper) {
  MiniRex body(Pose2(0.0, 0.0, 0.0), NoSlip());
  body.SetTarget({0.5, 0.5});
  const CollisionCheck wall_at_1m = [](const Pose2& p) { return p.x() + 0.125 > 1.0; };
  RunFor(body, 5.0, wall_at_1m);
  EXPECT_TRUE(body.bumper_pressed());
  EXPECT_LE(body.pose().x() + 0.125, 1.0);
  EXPECT_GT(body.pose().x() + 0.125, 0.99);
  // Backing away releases the switch after the debounce time.
  body.SetTarget({-0.2, -0.2});
  RunFor(body, 0.5, wall_at_1m);
  EXPECT_FALSE(body.bumper_pressed());
}

}  // namespace
}  // namespace cartomatic::sim
