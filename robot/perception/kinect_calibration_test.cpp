#include "robot/perception/kinect_calibration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "robot/perception/testing/synthetic_views.h"
#include "shared/testing/matchers.h"

namespace cartomatic::perception {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

// A mis-mounted Kinect: 3°, -2.5°, 4° and a few centimetres off nominal.
Eigen::Isometry3d MisMount() {
  return CameraInRobot(0.11, -0.03, 0.43, 3 * kDeg, -2.5 * kDeg, 4 * kDeg);
}

const Pose2 kLidar(0.05, 0.0, 0.0);

CalibrationOptions Options() {
  CalibrationOptions o;
  o.lidar_in_robot = kLidar;
  o.pixel_stride = 2;  // 320 x 240 synthetic frames.
  return o;
}

void ExpectMount(const CalibrationResult& r, const Eigen::Isometry3d& truth, double angle_tol,
                 double offset_tol) {
  const MountAngles a = MountAnglesOf(truth);
  EXPECT_NEAR(r.roll.value, a.roll, angle_tol);
  EXPECT_NEAR(r.pitch.value, a.pitch, angle_tol);
  EXPECT_NEAR(r.yaw.value, a.yaw, angle_tol);
  EXPECT_NEAR(r.x.value, truth.translation().x(), offset_tol);
  EXPECT_NEAR(r.y.value, truth.translation().y(), offset_tol);
  EXPECT_NEAR(r.z.value, truth.translation().z(), offset_tol);
  // The extrinsic is the one built from the parameters.
  EXPECT_TRUE(r.camera_in_robot.isApprox(truth, 0.01));
}

TEST(KinectCalibrationTest, RecoversAMisMountTurningInPlace) {
  const testing::SyntheticScene room = testing::RectangularRoom(5.0, 4.0);
  const std::vector<CalibrationView> views = testing::TurnInPlace(
      room, Pose2(2.0, 1.7, 0.3), 8, MisMount(), kLidar, testing::SyntheticSensorOptions{}, 1);
  const Result<CalibrationResult> r = CalibrateKinect(views, Options());
  ASSERT_THAT(r, IsOk());
  ExpectMount(*r, MisMount(), 0.1 * kDeg, 0.005);
  EXPECT_GE(r->walls_used, 6);
  EXPECT_EQ(r->views.size(), 8u);
  // A view facing a near wall sees too little floor; most see it.
  int floors = 0;
  for (const CalibrationViewUse& use : r->views) floors += use.floor ? 1 : 0;
  EXPECT_GE(floors, 6);
  // Residuals of the order of the noise, standard deviations small and honest.
  EXPECT_LT(r->residual_rms, 0.01);
  EXPECT_LT(r->floor_rms, 0.02);
  EXPECT_LT(r->line_rms, 0.015);
  EXPECT_GT(r->direction_ratio, 0.3);
  for (const ParameterEstimate* p : {&r->roll, &r->pitch, &r->yaw}) {
    EXPECT_GT(p->stddev, 0.0);
    EXPECT_LT(p->stddev, 0.1 * kDeg);
  }
  for (const ParameterEstimate* p : {&r->x, &r->y, &r->z}) {
    EXPECT_GT(p->stddev, 0.0);
    EXPECT_LT(p->stddev, 0.005);
  }
}

TEST(KinectCalibrationTest, ExactDataGivesTheExactMount) {
  testing::SyntheticSensorOptions exact;
  exact.depth_noise = 0.0;
  exact.lidar_sigma = 0.0;
  const std::vector<CalibrationView> views = testing::TurnInPlace(
      testing::RectangularRoom(6.0, 4.5), Pose2(2.5, 2.0, -0.2), 6, MisMount(), kLidar, exact, 2);
  const Result<CalibrationResult> r = CalibrateKinect(views, Options());
  ASSERT_THAT(r, IsOk());
  // Millimetre rounding of the depth is the only error left.
  ExpectMount(*r, MisMount(), 0.03 * kDeg, 0.002);
}

TEST(KinectCalibrationTest, IgnoresALowBoxTheLidarDoesNotSee) {
  testing::SyntheticScene room = testing::RectangularRoom(5.0, 4.0);
  // A 0.25 m high box face in front of the wall x = 5: the camera sees a
  // vertical plane there, the LIDAR (0.3 m up) sees the wall behind.
  room.walls.push_back({{4.0, 0.5}, {4.0, 3.5}, 0.25});
  const std::vector<CalibrationView> views = testing::TurnInPlace(
      room, Pose2(2.0, 2.0, 0.0), 8, MisMount(), kLidar, testing::SyntheticSensorOptions{}, 3);
  const Result<CalibrationResult> r = CalibrateKinect(views, Options());
  ASSERT_THAT(r, IsOk());
  ExpectMount(*r, MisMount(), 0.1 * kDeg, 0.005);
}

TEST(KinectCalibrationTest, RefusesAViewWithNoWall) {
  // An open floor: the walls are 20 m away, beyond the Kinect's range; the
  // LIDAR sees them.
  const std::vector<CalibrationView> views =
      testing::TurnInPlace(testing::RectangularRoom(40.0, 40.0), Pose2(20.0, 20.0, 0.0), 4,
                           MisMount(), kLidar, testing::SyntheticSensorOptions{}, 4);
  EXPECT_THAT(CalibrateKinect(views, Options()),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("yaw undetermined: no wall seen by both sensors")));
}

TEST(KinectCalibrationTest, RefusesViewsWithNoFloor) {
  testing::SyntheticScene room = testing::RectangularRoom(5.0, 4.0);
  room.floor = false;
  const std::vector<CalibrationView> views = testing::TurnInPlace(
      room, Pose2(2.0, 2.0, 0.0), 3, MisMount(), kLidar, testing::SyntheticSensorOptions{}, 5);
  EXPECT_THAT(CalibrateKinect(views, Options()),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("roll, pitch and height undetermined: no floor seen")));
}

TEST(KinectCalibrationTest, RefusesWallsInOneDirectionOnly) {
  // One long wall x = 3 in front of the robot, which does not turn: the wall
  // fixes x, nothing fixes y.
  testing::SyntheticScene scene;
  scene.walls.push_back({{3.0, -20.0}, {3.0, 20.0}, 2.5});
  std::mt19937_64 rng(6);
  std::vector<CalibrationView> views;
  for (int i = 0; i < 3; ++i) {
    views.push_back(testing::RenderView(scene, Pose2(1.0, 0.0, 0.05 * i), MisMount(), kLidar,
                                        testing::SyntheticSensorOptions{}, rng));
  }
  EXPECT_THAT(CalibrateKinect(views, Options()),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("walls in one direction only: y offset undetermined")));
  // Along a wall y = 0.8 that the camera sees obliquely ahead: the wall fixes
  // y, nothing fixes x.
  testing::SyntheticScene corridor;
  corridor.walls.push_back({{-20.0, 0.8}, {20.0, 0.8}, 2.5});
  std::vector<CalibrationView> side;
  for (int i = 0; i < 3; ++i) {
    side.push_back(testing::RenderView(corridor, Pose2(0.0, 0.0, 0.05 * i), MisMount(), kLidar,
                                       testing::SyntheticSensorOptions{}, rng));
  }
  EXPECT_THAT(CalibrateKinect(side, Options()),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("x offset undetermined")));
}

TEST(KinectCalibrationTest, RejectsBadInput) {
  EXPECT_THAT(CalibrateKinect({}, Options()),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("no views")));
  std::vector<CalibrationView> views =
      testing::TurnInPlace(testing::RectangularRoom(5.0, 4.0), Pose2(2.0, 2.0, 0.0), 2, MisMount(),
                           kLidar, testing::SyntheticSensorOptions{}, 7);
  views[1].frame.depth_mm.resize(10);
  EXPECT_THAT(CalibrateKinect(views, Options()),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("calibration view 1")));
  views[1].frame.depth_mm.resize(views[1].frame.intrinsics.PixelCount());
  views[0].scan.ranges.clear();
  EXPECT_THAT(CalibrateKinect(views, Options()),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("no beams")));
  CalibrationOptions bad = Options();
  bad.pixel_stride = 0;
  EXPECT_THAT(CalibrateKinect(views, bad),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("pixel_stride")));
}

}  // namespace
}  // namespace cartomatic::perception
