#include "robot/node/calibration_phase.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "robot/perception/testing/synthetic_views.h"

namespace cartomatic::node {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

// A robot turning at the commanded rate in a synthetic room; the camera at
// 10 Hz, the LIDAR at 40 Hz, 20 ms control cycles, all in simulated time.
struct Harness {
  perception::testing::SyntheticScene scene;
  Eigen::Isometry3d mount = CameraInRobot(0.1, 0.02, 0.47, 2 * kDeg, -3 * kDeg, 3 * kDeg);
  Pose2 lidar = Pose2(0.05, 0.0, 0.0);
  perception::testing::SyntheticSensorOptions sensors;
  std::mt19937_64 rng{1};
  Pose2 start = Pose2(2.0, 1.8, 0.1);

  Harness() {
    sensors.intrinsics = CameraIntrinsics::FromFieldOfView(160, 120, 57.0 * kDeg, 43.0 * kDeg);
  }

  // Runs 20 ms control cycles until done or `limit_s` simulated seconds.
  void Run(CalibrationPhase& phase, double limit_s) {
    Pose2 pose = start;
    const Time t0 = Time() + std::chrono::seconds(100);
    phase.Start(t0, pose.theta());
    for (int k = 0; k * 0.02 < limit_s && !phase.done(); ++k) {
      const Time now = t0 + std::chrono::milliseconds(20 * k);
      const double rate = phase.Step(now, pose.theta());
      pose = Pose2(pose.translation(), pose.theta() + rate * 0.02);
      if (k % 5 == 0 || k % 2 == 0) {
        perception::CalibrationView v =
            perception::testing::RenderView(scene, pose, mount, lidar, sensors, rng);
        if (k % 2 == 0) {  // Scans every 40 ms (sim: 25 ms; close enough here).
          v.scan.stamp = now;
          phase.OnScan(v.scan);
        }
        if (k % 5 == 0) {  // Frames every 100 ms.
          v.frame.stamp = now;
          phase.OnFrame(v.frame);
        }
      }
    }
  }
};

CalibrationPhaseOptions Options() {
  CalibrationPhaseOptions o;
  o.views = 8;
  return o;
}

perception::CalibrationOptions Fit(const Harness& h) {
  perception::CalibrationOptions o;
  o.lidar_in_robot = h.lidar;
  o.pixel_stride = 1;  // 160 x 120, the mission's resolution.
  return o;
}

TEST(CalibrationPhaseTest, TurnsThroughItsViewsAndCalibrates) {
  Harness h;
  h.scene = perception::testing::RectangularRoom(5.0, 4.0);
  CalibrationPhase phase(Options(), Fit(h));
  EXPECT_EQ(phase.status(), CalibrationState::kNone);
  h.Run(phase, 40.0);
  ASSERT_EQ(phase.status(), CalibrationState::kOk) << phase.refusal();
  const MountAngles truth = MountAnglesOf(h.mount);
  const MountAngles got = MountAnglesOf(phase.camera_in_robot());
  EXPECT_NEAR(got.roll, truth.roll, 0.15 * kDeg);
  EXPECT_NEAR(got.pitch, truth.pitch, 0.15 * kDeg);
  EXPECT_NEAR(got.yaw, truth.yaw, 0.15 * kDeg);
  EXPECT_LT((phase.camera_in_robot().translation() - h.mount.translation()).norm(), 0.01);
  EXPECT_GT(phase.residual(), 0.0);
  EXPECT_LT(phase.residual(), 0.01);
}

TEST(CalibrationPhaseTest, RefusedInAnOpenHallKeepsTheNominalMount) {
  Harness h;
  h.scene = perception::testing::RectangularRoom(40.0, 40.0);
  h.start = Pose2(20.0, 20.0, 0.0);  // The walls beyond the Kinect's 4.5 m.
  CalibrationPhaseOptions o = Options();
  o.views = 4;
  CalibrationPhase phase(o, Fit(h));
  h.Run(phase, 40.0);
  ASSERT_EQ(phase.status(), CalibrationState::kRefused);
  EXPECT_THAT(phase.refusal(), HasSubstr("no wall seen by both sensors"));
  EXPECT_TRUE(phase.camera_in_robot().isApprox(NominalCameraInRobot()));
  EXPECT_EQ(phase.residual(), 0.0);
}

TEST(CalibrationPhaseTest, BudgetEndsThePhaseWithoutFrames) {
  Harness h;
  CalibrationPhaseOptions o = Options();
  o.budget = std::chrono::seconds(2);
  CalibrationPhase phase(o, Fit(h));
  const Time t0 = Time() + std::chrono::seconds(5);
  phase.Start(t0, 0.0);
  EXPECT_EQ(phase.status(), CalibrationState::kRunning);
  EXPECT_EQ(phase.Step(t0 + std::chrono::seconds(1), 0.0), 0.0);  // At rest, waiting for a frame.
  phase.Step(t0 + std::chrono::seconds(3), 0.0);
  EXPECT_EQ(phase.status(), CalibrationState::kRefused);
  EXPECT_THAT(phase.refusal(), HasSubstr("no views"));
}

TEST(CalibrationPhaseTest, DisabledStaysNone) {
  Harness h;
  CalibrationPhaseOptions o = Options();
  o.enabled = false;
  CalibrationPhase phase(o, Fit(h));
  phase.Start(Time(), 0.0);
  EXPECT_EQ(phase.status(), CalibrationState::kNone);
  EXPECT_EQ(phase.Step(Time() + std::chrono::seconds(1), 0.0), 0.0);
}

}  // namespace
}  // namespace cartomatic::node
