#include "robot/node/blocked_recovery.h"

#include <gmock/gmock.h>

#include <chrono>
#include <cmath>
#include <vector>

namespace cartomatic::node {
namespace {

using control::FollowerState;
using control::TrackCommand;

// Times in whole milliseconds, so that deadlines fall exactly on control steps.
Time At(double seconds) { return Time(std::chrono::milliseconds(std::lround(seconds * 1000))); }

// 4 m x 2 m at 5 cm with a wall across x = `wall_x`.
DistanceMap WallAt(double wall_x) {
  Grid2D<uint8_t> obstacles(MapLimits(0.05, Eigen::Vector2d::Zero(), 80, 40), 0);
  const int i = obstacles.limits().WorldToCell(Eigen::Vector2d(wall_x, 0.0)).x();
  for (int j = 0; j < obstacles.height(); ++j) obstacles.at(i, j) = 1;
  return DistanceMap::ComputeExact(obstacles, 1.0);
}

const TrackCommand kDrive{0.3, 0.3, FollowerState::kFollowing};  // Commanding 0.3 m/s.

// Steps of 50 ms from `from` up to (excluding) `to`, at a fixed pose; the steps' results.
std::vector<RecoveryStep> Hold(BlockedRecovery& recovery, double from, double to, const Pose2& pose,
                               const TrackCommand& command, const DistanceMap& map) {
  std::vector<RecoveryStep> steps;
  for (int k = 0; from + 0.05 * k < to - 1e-9; ++k) {
    steps.push_back(recovery.Update(At(from + 0.05 * k), pose, command, map));
  }
  return steps;
}

TEST(BlockedRecoveryTest, ARobotThatDoesNotMoveBacksOffAwayFromTheNearerObstacle) {
  const BlockedRecoveryOptions options{.blocked_timeout = 2.0, .speed = 0.1, .duration = 1.5};
  BlockedRecovery recovery(options);
  const DistanceMap map = WallAt(2.3);  // 0.3 m ahead of the robot, nothing behind.
  const Pose2 wedged(2.0, 1.0, 0.0);    // Facing the wall (+x).

  // Commanding 0.3 m/s without moving: nothing for blocked_timeout...
  for (const RecoveryStep& s : Hold(recovery, 10.0, 12.0, wedged, kDrive, map)) {
    EXPECT_FALSE(s.command);
    EXPECT_FALSE(s.replan);
  }
  EXPECT_EQ(recovery.recoveries(), 0);
  // ...then recovery_speed backwards, away from the wall, for recovery_time...
  for (const RecoveryStep& s : Hold(recovery, 12.0, 13.5, wedged, kDrive, map)) {
    ASSERT_TRUE(s.command);
    EXPECT_DOUBLE_EQ(s.command->left, -0.1);
    EXPECT_DOUBLE_EQ(s.command->right, -0.1);
  }
  EXPECT_EQ(recovery.recoveries(), 1);
  // ...then the robot re-plans and follows again.
  const RecoveryStep after = recovery.Update(At(13.5), wedged, kDrive, map);
  EXPECT_FALSE(after.command);
  EXPECT_TRUE(after.replan);
}

TEST(BlockedRecoveryTest, BacksOffForwardWhenTheObstacleIsBehind) {
  BlockedRecovery recovery({});
  const DistanceMap map = WallAt(1.7);  // 0.3 m behind.
  const Pose2 wedged(2.0, 1.0, 0.0);
  Hold(recovery, 10.0, 12.0, wedged, kDrive, map);
  const RecoveryStep s = recovery.Update(At(12.0), wedged, kDrive, map);
  ASSERT_TRUE(s.command);
  EXPECT_GT(s.command->left, 0.0);
  EXPECT_GT(s.command->right, 0.0);
}

TEST(BlockedRecoveryTest, AttemptsCycleThroughAwayBackLeftRightUntilTheRobotMoves) {
  const BlockedRecoveryOptions options{.blocked_timeout = 2.0, .speed = 0.1, .duration = 1.5};
  BlockedRecovery recovery(options);
  const DistanceMap map = WallAt(2.3);
  const Pose2 wedged(2.0, 1.0, 0.0);
  // One attempt: blocked since `start` (the last time the robot was seen
  // moving, or a back-off ended); returns the back-off command.
  auto attempt = [&](double start) {
    Hold(recovery, start + 0.05, start + 2.0, wedged, kDrive, map);
    const RecoveryStep s = recovery.Update(At(start + 2.0), wedged, kDrive, map);
    Hold(recovery, start + 2.05, start + 3.5, wedged, kDrive, map);
    EXPECT_TRUE(recovery.Update(At(start + 3.5), wedged, kDrive, map).replan);
    return s.command.value_or(TrackCommand{});
  };
  recovery.Update(At(10.0), wedged, kDrive, map);
  const TrackCommand away = attempt(10.0);
  const TrackCommand back = attempt(13.5);
  const TrackCommand left = attempt(17.0);
  const TrackCommand right = attempt(20.5);
  EXPECT_DOUBLE_EQ(away.left, -0.1);
  EXPECT_DOUBLE_EQ(away.right, -0.1);
  EXPECT_DOUBLE_EQ(back.left, 0.1);
  EXPECT_DOUBLE_EQ(back.right, 0.1);
  EXPECT_EQ(left.state, FollowerState::kTurningInPlace);
  EXPECT_DOUBLE_EQ(left.left, -0.1);
  EXPECT_DOUBLE_EQ(left.right, 0.1);
  EXPECT_DOUBLE_EQ(right.left, 0.1);
  EXPECT_DOUBLE_EQ(right.right, -0.1);
  EXPECT_EQ(recovery.recoveries(), 4);

  // Two attempts (away, back), then the robot moves: the next attempt starts
  // over with the move away instead of turning left.
  BlockedRecovery again(options);
  again.Update(At(10.0), wedged, kDrive, map);
  for (double start : {10.0, 13.5}) {
    Hold(again, start + 0.05, start + 3.55, wedged, kDrive, map);
  }
  EXPECT_EQ(again.recoveries(), 2);
  again.Update(At(17.5), Pose2(1.9, 1.0, 0.0), kDrive, map);  // Moved 10 cm.
  Hold(again, 17.55, 19.5, Pose2(1.9, 1.0, 0.0), kDrive, map);
  const RecoveryStep third = again.Update(At(19.5), Pose2(1.9, 1.0, 0.0), kDrive, map);
  ASSERT_TRUE(third.command);
  EXPECT_EQ(third.command->state, FollowerState::kStoppedByMap);
  EXPECT_DOUBLE_EQ(third.command->left, -0.1);
  EXPECT_DOUBLE_EQ(third.command->right, -0.1);
}

TEST(BlockedRecoveryTest, AMovingStoppedOrArrivedRobotIsLeftAlone) {
  BlockedRecovery recovery({});
  const DistanceMap map = WallAt(3.5);
  // Driving at 0.3 m/s along x: it moves 1.5 cm per step, 5 cm within 0.2 s.
  for (int k = 0; k < 100; ++k) {
    const Pose2 pose(0.5 + 0.015 * k, 1.0, 0.0);
    EXPECT_FALSE(recovery.Update(At(10.0 + 0.05 * k), pose, kDrive, map).command);
  }
  // Standing still, but not commanding motion.
  const Pose2 parked(2.0, 1.0, 0.0);
  for (FollowerState state : {FollowerState::kIdle, FollowerState::kArrived}) {
    for (const RecoveryStep& s :
         Hold(recovery, 20.0, 30.0, parked, TrackCommand{0.0, 0.0, state}, map)) {
      EXPECT_FALSE(s.command);
    }
  }
  EXPECT_EQ(recovery.recoveries(), 0);
}

TEST(BlockedRecoveryTest, CancelEndsABackOffWithoutARePlan) {
  BlockedRecovery recovery({});
  const DistanceMap map = WallAt(2.3);
  const Pose2 wedged(2.0, 1.0, 0.0);
  Hold(recovery, 10.0, 12.0, wedged, kDrive, map);
  ASSERT_TRUE(recovery.Update(At(12.0), wedged, kDrive, map).command);
  recovery.Cancel();  // The mission was aborted.
  const RecoveryStep s =
      recovery.Update(At(12.05), wedged, TrackCommand{0.0, 0.0, FollowerState::kIdle}, map);
  EXPECT_FALSE(s.command);
  EXPECT_FALSE(s.replan);
}

TEST(BlockedRecoveryTest, RebaseKeepsTheBackOffGoingOnTheNewClock) {
  BlockedRecovery recovery({});  // recovery_time 1.5 s.
  const DistanceMap map = WallAt(2.3);
  const Pose2 wedged(2.0, 1.0, 0.0);
  Hold(recovery, 100.0, 102.0, wedged, kDrive, map);
  ASSERT_TRUE(recovery.Update(At(102.0), wedged, kDrive, map).command);  // Until 103.5 s.
  recovery.RebaseTime(-FromSeconds(100.0));                              // 102 s is now 2 s.
  EXPECT_TRUE(recovery.Update(At(3.45), wedged, kDrive, map).command);
  EXPECT_TRUE(recovery.Update(At(3.5), wedged, kDrive, map).replan);
}

}  // namespace
}  // namespace cartomatic::node
