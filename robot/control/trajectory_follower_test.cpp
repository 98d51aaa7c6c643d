#include "robot/control/trajectory_follower.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "shared/testing/matchers.h"

namespace cartomatic::control {
namespace {

using planning::Trajectory;
using planning::TrajectoryPoint;

constexpr double kDt = 0.02;  // 50 Hz control loop.

// Appends a straight leg at constant speed from the last sample to `to`.
void AddLeg(Trajectory& t, const Eigen::Vector2d& to, double speed) {
  const TrajectoryPoint from = t.back();
  const Eigen::Vector2d d = to - from.pose.translation();
  const double heading = std::atan2(d.y(), d.x());
  const int n = static_cast<int>(std::ceil(d.norm() / 0.02));
  for (int i = 1; i <= n; ++i) {
    t.push_back({from.t + d.norm() / speed * i / n,
                 Pose2(from.pose.translation() + d * i / n, heading), i == n ? 0.0 : speed, 0.0});
  }
}

// Appends a turn in place to `heading`.
void AddTurn(Trajectory& t, double heading, double rate) {
  const TrajectoryPoint from = t.back();
  const double turn = NormalizeAngle(heading - from.pose.theta());
  const int n = 20;
  for (int i = 1; i <= n; ++i) {
    t.push_back({from.t + std::abs(turn) / rate * i / n,
                 Pose2(from.pose.translation(), from.pose.theta() + turn * i / n), 0.0,
                 std::copysign(rate, turn)});
  }
}

// Distance from p to the polyline through the trajectory's samples.
double DistanceToPath(const Trajectory& t, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < t.size(); ++i) {
    const Eigen::Vector2d a = t[i - 1].pose.translation(), b = t[i].pose.translation();
    const double len2 = (b - a).squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + s * (b - a) - p).norm());
  }
  return best;
}

// The robot in the loop: tracks follow the command within the acceleration
// limit (the motor speed loop), the body moves by the skid-steer kinematics.
struct Robot {
  Pose2 pose;
  double left = 0.0;
  double right = 0.0;
  double skid = 0.75;

  void Step(const TrackCommand& c, double dt) {
    const double step = 1.0 * dt;
    left += std::clamp(c.left - left, -step, step);
    right += std::clamp(c.right - right, -step, step);
    const double v = 0.5 * (left + right);
    const double w = skid * (right - left) / 0.20;
    const double theta = pose.theta() + w * dt;
    if (std::abs(w) < 1e-9) {
      pose = Pose2(
          pose.translation() + v * dt * Eigen::Vector2d(pose.cos_theta(), pose.sin_theta()), theta);
    } else {
      pose = Pose2(pose.translation() + v / w *
                                            Eigen::Vector2d(std::sin(theta) - pose.sin_theta(),
                                                            pose.cos_theta() - std::cos(theta)),
                   theta);
    }
  }
};

struct RunResult {
  std::vector<TrackCommand> commands;
  std::vector<Pose2> poses;
  FollowerState final_state = FollowerState::kIdle;
};

// Runs the loop for at most `seconds`; `range` gives the front sonar reading.
template <typename RangeFn>
RunResult RunLoop(TrajectoryFollower& follower, Robot& robot, double seconds,
                  const DistanceMap* map, RangeFn range) {
  RunResult r;
  for (int k = 0; k < static_cast<int>(seconds / kDt); ++k) {
    const TrackCommand c = follower.Update(robot.pose, kDt, map, range(robot.pose));
    r.commands.push_back(c);
    r.final_state = c.state;
    if (c.state == FollowerState::kArrived) break;
    robot.Step(c, kDt);
    r.poses.push_back(robot.pose);
  }
  return r;
}

std::optional<double> NoSonar(const Pose2&) { return std::nullopt; }

Trajectory StraightPath() {
  Trajectory t = {{0.0, Pose2(0.0, 0.0, 0.0), 0.0, 0.0}};
  AddLeg(t, {3.0, 0.0}, 0.4);
  return t;
}

TEST(TrajectoryFollowerTest, FollowsAStraightPathFromAnOffsetStart) {
  const Trajectory path = StraightPath();
  TrajectoryFollower follower;
  follower.SetTrajectory(path);
  Robot robot{Pose2(0.0, 0.08, 0.15)};
  const RunResult r = RunLoop(follower, robot, 30.0, nullptr, NoSonar);
  EXPECT_EQ(r.final_state, FollowerState::kArrived);
  EXPECT_THAT(robot.pose, testing::IsNearly(Pose2(3.0, 0.0, robot.pose.theta()), 0.06));
  // Converges: never much worse than the initial offset, on the path after 3 s.
  for (size_t i = 0; i < r.poses.size(); ++i) {
    const double error = DistanceToPath(path, r.poses[i].translation());
    EXPECT_LT(error, i < 150 ? 0.12 : 0.02) << "at " << i * kDt << " s";
  }
}

TEST(TrajectoryFollowerTest, FollowsAnLPathWithATurnInPlace) {
  Trajectory path = {{0.0, Pose2(0.0, 0.0, 0.0), 0.0, 0.0}};
  AddLeg(path, {2.0, 0.0}, 0.4);
  AddTurn(path, std::numbers::pi / 2, 2.0);
  AddLeg(path, {2.0, 2.0}, 0.4);
  TrajectoryFollower follower;
  follower.SetTrajectory(path);
  Robot robot{Pose2(0.0, 0.0, 0.0)};
  const RunResult r = RunLoop(follower, robot, 40.0, nullptr, NoSonar);
  EXPECT_EQ(r.final_state, FollowerState::kArrived);
  EXPECT_LT((robot.pose.translation() - Eigen::Vector2d(2.0, 2.0)).norm(), 0.06);
  bool turned_in_place = false;
  for (size_t i = 0; i < r.poses.size(); ++i) {
    EXPECT_LT(DistanceToPath(path, r.poses[i].translation()), 0.15) << i;
    turned_in_place |= r.commands[i].state == FollowerState::kTurningInPlace;
  }
  EXPECT_TRUE(turned_in_place);
}

TEST(TrajectoryFollowerTest, RespectsTrackSpeedAndAccelerationLimits) {
  Trajectory path = {{0.0, Pose2(0.0, 0.0, 0.0), 0.0, 0.0}};
  AddLeg(path, {2.0, 0.0}, 0.5);   // A plan at the limit ...
  AddLeg(path, {2.0, -1.5}, 0.5);  // ... with a sharp corner.
  TrajectoryFollowerOptions options;
  TrajectoryFollower follower(options);
  follower.SetTrajectory(path);
  Robot robot{Pose2(0.0, 0.0, std::numbers::pi / 2)};  // Facing away: turns first.
  const RunResult r = RunLoop(follower, robot, 40.0, nullptr, NoSonar);
  EXPECT_EQ(r.final_state, FollowerState::kArrived);
  TrackCommand previous;
  for (const TrackCommand& c : r.commands) {
    EXPECT_LE(std::abs(c.left), options.max_track_speed + 1e-12);
    EXPECT_LE(std::abs(c.right), options.max_track_speed + 1e-12);
    if (c.state != FollowerState::kArrived) {
      EXPECT_LE(std::abs(c.left - previous.left), options.max_track_acceleration * kDt + 1e-12);
      EXPECT_LE(std::abs(c.right - previous.right), options.max_track_acceleration * kDt + 1e-12);
    }
    previous = c;
  }
}

// A wall across the path at x = 2 that the trajectory (planned before it
// appeared) runs through.
DistanceMap WallAcrossThePath() {
  Grid2D<uint8_t> obstacles(MapLimits(0.05, Eigen::Vector2d(-1.0, -1.0), 100, 40), 0);
  for (int j = 0; j < obstacles.height(); ++j) {
    for (int i = 0; i < obstacles.width(); ++i) {
      const double x = obstacles.limits().CellCenter(CellIndex(i, j)).x();
      if (x > 2.0 && x < 2.1) obstacles.at(i, j) = 1;
    }
  }
  return DistanceMap::ComputeExact(obstacles, 1.0);
}

TEST(TrajectoryFollowerTest, StopsBeforeAnObstacleInTheDistanceMap) {
  const DistanceMap map = WallAcrossThePath();
  TrajectoryFollower follower;
  follower.SetTrajectory(StraightPath());
  Robot robot{Pose2(0.0, 0.0, 0.0)};
  const RunResult r = RunLoop(follower, robot, 20.0, &map, NoSonar);
  EXPECT_EQ(r.final_state, FollowerState::kStoppedByMap);
  EXPECT_NEAR(robot.left + robot.right, 0.0, 1e-9);  // Standing.
  // The 0.25 m body's front stays clear of the wall (first wall cell centre 2.025 m).
  EXPECT_LT(robot.pose.x() + 0.125, 2.0);
  EXPECT_GT(robot.pose.x(), 1.5);  // It did drive up to it.
}

TEST(TrajectoryFollowerTest, StopsWhenTheFrontSonarSeesAnObstacle) {
  TrajectoryFollower follower;
  follower.SetTrajectory(StraightPath());
  Robot robot{Pose2(0.0, 0.0, 0.0)};
  // A box at x = 1.5 that is not in any map; the sonar sits on the front face.
  const auto sonar = [](const Pose2& p) -> std::optional<double> { return 1.5 - (p.x() + 0.125); };
  const RunResult r = RunLoop(follower, robot, 20.0, nullptr, sonar);
  EXPECT_EQ(r.final_state, FollowerState::kStoppedBySonar);
  EXPECT_LT(robot.pose.x() + 0.125, 1.5);
  EXPECT_GT(robot.pose.x() + 0.125, 1.3);
}

TEST(TrajectoryFollowerTest, IdleWithoutATrajectoryAndDeterministic) {
  TrajectoryFollower idle;
  EXPECT_EQ(idle.Update(Pose2(), kDt, nullptr, std::nullopt).state, FollowerState::kIdle);
  TrajectoryFollower a, b;
  a.SetTrajectory(StraightPath());
  b.SetTrajectory(StraightPath());
  Robot ra{Pose2(0.0, 0.1, 0.0)}, rb{Pose2(0.0, 0.1, 0.0)};
  const RunResult x = RunLoop(a, ra, 5.0, nullptr, NoSonar);
  const RunResult y = RunLoop(b, rb, 5.0, nullptr, NoSonar);
  ASSERT_EQ(x.commands.size(), y.commands.size());
  for (size_t i = 0; i < x.commands.size(); ++i) {
    EXPECT_EQ(x.commands[i].left, y.commands[i].left);
    EXPECT_EQ(x.commands[i].right, y.commands[i].right);
  }
}

}  // namespace
}  // namespace cartomatic::control
