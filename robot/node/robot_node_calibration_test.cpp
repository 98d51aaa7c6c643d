// The node's calibration phase at the mission's start (issue 14 §3): with
// RGB-D on, RobotNode turns in place and calibrates before exploring; with it
// off, it skips the phase. Driven by hand in simulated time: a synthetic room
// (robot/perception/testing), 20 Hz ticks, scans at 40 Hz, frames at 10 Hz.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "robot/node/robot_node.h"
#include "robot/perception/testing/synthetic_views.h"

namespace cartomatic::node {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct DriveResult {
  CalibrationState state = CalibrationState::kNone;
  double turned = 0.0;                 // Total heading change (rad).
  double seconds_to_done = -1.0;       // Simulated time to OK / REFUSED.
  int keyframes_at_done = -1;          // SLAM keyframes when the phase ended.
  int sent_at_done = -1;               // LIDAR keyframes for the station by then.
  double heading_error_at_done = 0.0;  // SLAM - true heading then (rad).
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
      run.keyframes_at_done = node.slam().keyframes();
      run.sent_at_done = static_cast<int>(node.TakeKeyframes().size());
      run.heading_error_at_done = NormalizeAngle(node.slam().pose().theta() - truth.theta());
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

// The spin is localised against the map of the start pose's scans: none of
// its scans goes into the SLAM map, the station gets them as LIDAR keyframes
// as before, and insertions resume after the phase. (The heading bound is loose: in this
// synthetic room the match at rest is 0.3-0.6 deg off with either rule.)
TEST(RobotNodeCalibrationTest, TheSpinInsertsNoScan) {
  RobotNodeOptions options;
  options.rgbd = true;
  RobotNode node(0, Pose2(2.0, 1.8, 0.0), options);
  const DriveResult run = Drive(node, NominalCameraInRobot(), 20.0);
  ASSERT_EQ(run.state, CalibrationState::kOk) << node.calibration().refusal();
  EXPECT_EQ(run.keyframes_at_done, 1);  // The first scan only, at the start pose.
  EXPECT_LT(std::abs(run.heading_error_at_done), 1.0 * kDeg);
  EXPECT_GE(node.slam().keyframes(), 2);  // Inserting again after the phase.
  // The station still gets the spin's views at the keyframe spacing (15 deg).
  EXPECT_GE(run.sent_at_done, 20);

  RobotNodeOptions spin_inserts = options;
  spin_inserts.calibration.hold_map = false;
  RobotNode old_rule(0, Pose2(2.0, 1.8, 0.0), spin_inserts);
  const DriveResult before = Drive(old_rule, NominalCameraInRobot(), 20.0);
  ASSERT_EQ(before.state, CalibrationState::kOk);
  EXPECT_GT(before.keyframes_at_done, 10);  // A keyframe each 15 deg of the 330.
  EXPECT_NEAR(before.sent_at_done, run.sent_at_done, 3);
  EXPECT_LT(std::abs(before.heading_error_at_done), 1.0 * kDeg);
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
