// The node's calibration phase at the mission's start (issue 14 §3): with
// RGB-D on, RobotNode turns in place and calibrates before exploring; with it
// off, it skips the phase. Driven by hand in simulated time: a synthetic room
// (robot/perception/testing), 20 Hz ticks, scans at 40 Hz, frames at 10 Hz.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "robot/node/robot_node.h"
#include "robot/perception/testing/synthetic_views.h"

namespace cartomatic::node {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct DriveResult {
  CalibrationState state = CalibrationState::kNone;
  double turned = 0.0;            // Total heading change (rad).
  double seconds_to_done = -1.0;  // Simulated time to OK / REFUSED.
};

DriveResult Drive(RobotNode& node, const Eigen::Isometry3d& mount, double seconds) {
  const perception::testing::SyntheticScene room = perception::testing::RectangularRoom(5.0, 4.0);
  perception::testing::SyntheticSensorOptions sensors;
  sensors.intrinsics = CameraIntrinsics::FromFieldOfView(160, 120, 57.0 * kDeg, 43.0 * kDeg);
  std::mt19937_64 rng(3);
  Pose2 truth(2.0, 1.8, 0.0);
  const Time t0 = Time() + std::chrono::seconds(1);
  EXPECT_TRUE(node.OnCommand(MissionCommand::Of(MissionCommandKind::kStart), t0).ok());
  DriveResult run;
  const double separation = RobotNodeOptions{}.follower.track_separation;
  for (int k = 0; k * 0.025 < seconds; ++k) {  // 25 ms steps: a scan each.
    const Time now = t0 + std::chrono::milliseconds(25 * k);
    perception::CalibrationView v =
        perception::testing::RenderView(room, truth, mount, Pose2(), sensors, rng);
    v.scan.stamp = now;
    node.OnScan(v.scan);
    if (k % 4 == 0) {
      v.frame.stamp = now;
      node.OnCalibrationFrame(v.frame);
    }
    if (k % 2 == 0) {
      const control::TrackCommand c = node.Tick(now);
      const double rate = (c.right - c.left) / separation;
      truth = Pose2(truth.translation(), truth.theta() + rate * 0.05);
      if (run.seconds_to_done < 0.0) run.turned += std::abs(rate * 0.05);
    }
    const CalibrationState s = node.status().calibration;
    if (run.seconds_to_done < 0.0 &&
        (s == CalibrationState::kOk || s == CalibrationState::kRefused)) {
      run.seconds_to_done = 0.025 * k;
    }
    run.state = s;
  }
  return run;
}

TEST(RobotNodeCalibrationTest, CalibratesTurningInPlaceBeforeExploring) {
  RobotNodeOptions options;
  options.rgbd = true;
  RobotNode node(0, Pose2(2.0, 1.8, 0.0), options);
  const Eigen::Isometry3d mount = CameraInRobot(0.1, -0.02, 0.47, 2 * kDeg, -2 * kDeg, 3 * kDeg);
  const DriveResult run = Drive(node, mount, 40.0);
  ASSERT_EQ(run.state, CalibrationState::kOk) << node.calibration().refusal();
  // 12 views 30° apart (11 steps), within the 30 s budget.
  EXPECT_NEAR(run.turned, 11.0 / 12.0 * 2.0 * std::numbers::pi, 0.2);
  EXPECT_GT(run.seconds_to_done, 5.0);
  EXPECT_LT(run.seconds_to_done, 30.0);
  const MountAngles a = MountAnglesOf(mount), e = MountAnglesOf(node.camera_in_robot());
  EXPECT_NEAR(e.roll, a.roll, 0.2 * kDeg);
  EXPECT_NEAR(e.pitch, a.pitch, 0.2 * kDeg);
  EXPECT_NEAR(e.yaw, a.yaw, 0.2 * kDeg);
  EXPECT_LT((node.camera_in_robot().translation() - mount.translation()).norm(), 0.01);
  EXPECT_GT(node.status().calibration_residual, 0.0);
  EXPECT_LT(node.status().calibration_residual, 0.01);
}

TEST(RobotNodeCalibrationTest, SkippedWithRgbdOff) {
  RobotNode node(0, Pose2(2.0, 1.8, 0.0), RobotNodeOptions{});
  const DriveResult run = Drive(node, NominalCameraInRobot(), 3.0);
  EXPECT_EQ(run.state, CalibrationState::kNone);
  EXPECT_TRUE(node.camera_in_robot().isApprox(NominalCameraInRobot()));
  EXPECT_EQ(node.status().calibration_residual, 0.0);
}

}  // namespace
}  // namespace cartomatic::node
