// CalibrateKinect against the simulated Kinect and LIDAR (robot/sim) in a
// generated building, noise on (issue 14 tests: "calibration recovers a known
// mis-mount; refuses a view that sees no wall").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "robot/perception/kinect_calibration.h"
#include "robot/sim/calibration_sequence.h"
#include "shared/testing/matchers.h"

namespace cartomatic::perception {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<CalibrationView> ToViews(std::vector<sim::RgbdScanPair> pairs) {
  std::vector<CalibrationView> views;
  for (sim::RgbdScanPair& p : pairs) views.push_back({std::move(p.frame), std::move(p.scan)});
  return views;
}

sim::TurnInPlaceOptions Sensors() {
  sim::TurnInPlaceOptions o;
  o.kinect.width = 320;
  o.kinect.height = 240;
  o.lidar.mount = Pose2(0.05, 0.0, 0.0);
  return o;
}

CalibrationOptions Options(const sim::TurnInPlaceOptions& sensors) {
  CalibrationOptions o;
  o.lidar_in_robot = sensors.lidar.mount;
  o.pixel_stride = 2;
  return o;
}

TEST(KinectCalibrationSimTest, RecoversAKnownMisMountInAGeneratedRoom) {
  sim::BuildingOptions b;
  b.seed = 5;
  b.rooms = 4;
  b.length = 20.0;
  Result<sim::GeneratedScene> scene = sim::GenerateScene3D(b, sim::GeneratedWorld3DOptions{});
  ASSERT_THAT(scene, IsOk());
  const Eigen::Isometry3d truth =
      CameraInRobot(0.05, 0.04, 0.48, -2.0 * kDeg, 3.5 * kDeg, -4.0 * kDeg);
  const sim::TurnInPlaceOptions sensors = Sensors();
  std::mt19937_64 rng(11);
  const Eigen::Vector2d centre = scene->building.room_centres[1];
  const std::vector<CalibrationView> views = ToViews(sim::SimulateTurnInPlace(
      *scene->world, *scene->world3d, Pose2(centre, 0.2), truth, sensors, rng));
  const Result<CalibrationResult> r = CalibrateKinect(views, Options(sensors));
  ASSERT_THAT(r, IsOk());
  const MountAngles a = MountAnglesOf(truth);
  EXPECT_NEAR(r->roll.value, a.roll, 0.2 * kDeg);
  EXPECT_NEAR(r->pitch.value, a.pitch, 0.2 * kDeg);
  EXPECT_NEAR(r->yaw.value, a.yaw, 0.2 * kDeg);
  EXPECT_NEAR(r->x.value, truth.translation().x(), 0.01);
  EXPECT_NEAR(r->y.value, truth.translation().y(), 0.01);
  EXPECT_NEAR(r->z.value, truth.translation().z(), 0.01);
  EXPECT_GE(r->walls_used, 4);
  EXPECT_LT(r->residual_rms, 0.02);
}

TEST(KinectCalibrationSimTest, RefusesViewsThatSeeNoWall) {
  // The middle of a wide hall: the Kinect (4.5 m) sees only the floor.
  Grid2D<uint8_t> occupancy(MapLimits(0.05, Eigen::Vector2d::Zero(), 400, 400), 0);
  for (int i = 0; i < 400; ++i) {
    for (const int j : {0, 399}) {
      occupancy.at(i, j) = 100;
      occupancy.at(j, i) = 100;
    }
  }
  const sim::World world(occupancy);
  Result<sim::World3D> world3d = sim::World3D::Create(world, sim::DefaultDescription(world));
  ASSERT_THAT(world3d, IsOk());
  sim::TurnInPlaceOptions sensors = Sensors();
  sensors.views = 4;
  std::mt19937_64 rng(12);
  const std::vector<CalibrationView> views = ToViews(sim::SimulateTurnInPlace(
      world, *world3d, Pose2(10.0, 10.0, 0.0),
      CameraInRobot(0.08, 0.0, 0.45, 1.0 * kDeg, 2.0 * kDeg, 0.0), sensors, rng));
  EXPECT_THAT(CalibrateKinect(views, Options(sensors)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("no wall seen by both sensors")));
}

}  // namespace
}  // namespace cartomatic::perception
