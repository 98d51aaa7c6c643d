#include "shared/core/rgbd.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cartomatic {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(RgbdTest, KinectFieldOfViewGivesItsFocalLength) {
  const CameraIntrinsics k = CameraIntrinsics::FromFieldOfView(640, 480, 57 * kDeg, 43 * kDeg);
  EXPECT_NEAR(k.fx, 589.4, 0.5);  // 320 / tan(28.5°).
  EXPECT_NEAR(k.fy, 609.4, 0.5);  // 240 / tan(21.5°).
  EXPECT_TRUE(k.Validate().ok());
  const CameraIntrinsics q = k.Scaled(160, 120);
  EXPECT_NEAR(q.fx, k.fx / 4, 1e-9);
  // The image edge maps to the same ray at both resolutions.
  EXPECT_NEAR(k.Ray(-0.5, 0).x(), q.Ray(-0.5, 0).x(), 1e-12);
}

TEST(RgbdTest, ValidateNamesWhatIsWrong) {
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromFieldOfView(4, 3, 1.0, 0.8);
  f.depth_mm.assign(11, 0);
  const Status s = f.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("11 depth values"), std::string::npos) << s.message();
  f.depth_mm.assign(12, 0);
  f.rgb.assign(5, 0);
  EXPECT_FALSE(f.Validate().ok());
  f.rgb.assign(36, 0);
  EXPECT_TRUE(f.Validate().ok());
}

TEST(RgbdTest, NominalMountLooksForward) {
  const Eigen::Isometry3d c = NominalCameraInRobot();
  // The optical axis (camera z) points along the robot's x, image down is -z.
  EXPECT_TRUE((c.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((c.linear() * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((c.linear() * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY()));
}

TEST(RgbdTest, MountAnglesRoundTrip) {
  for (double roll : {-4.0, 0.0, 3.0}) {
    for (double pitch : {-5.0, 2.0}) {
      for (double yaw : {-3.0, 0.5, 5.0}) {
        const MountAngles a =
            MountAnglesOf(CameraInRobot(0.1, 0.02, 0.4, roll * kDeg, pitch * kDeg, yaw * kDeg));
        EXPECT_NEAR(a.roll, roll * kDeg, 1e-12);
        EXPECT_NEAR(a.pitch, pitch * kDeg, 1e-12);
        EXPECT_NEAR(a.yaw, yaw * kDeg, 1e-12);
      }
    }
  }
  // Positive pitch tips the optical axis down towards the floor.
  const Eigen::Vector3d axis =
      CameraInRobot(0, 0, 0.4, 0, 10 * kDeg, 0).linear() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(axis.z(), 0.0);
}

TEST(RgbdTest, LiftPose2KeepsTheFloor) {
  const Eigen::Isometry3d t = LiftPose2(Pose2{1.0, 2.0, M_PI / 2});
  EXPECT_TRUE((t * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 3, 0)));
}

}  // namespace
}  // namespace cartomatic
