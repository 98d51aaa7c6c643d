#include "robot/perception/line_fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "robot/perception/testing/synthetic_views.h"
#include "shared/testing/matchers.h"

namespace cartomatic::perception {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(LineFitTest, ScanPointsGoThroughTheMount) {
  LaserScan scan;
  scan.angle_min = 0.0;
  scan.angle_increment = 0.5 * std::numbers::pi;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  scan.ranges = {1.0f, 2.0f, 30.0f};  // The third: no return.
  const std::vector<Eigen::Vector2d> p = ScanPointsInRobot(scan, Pose2(0.1, 0.0, 0.0));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR((p[0] - Eigen::Vector2d(1.1, 0.0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((p[1] - Eigen::Vector2d(0.1, 2.0)).norm(), 0.0, 1e-6);
}

TEST(LineFitTest, FindsTheWallsOfARoomInAScan) {
  // A 5 x 4 m room seen from (1.5, 1.2) at 20°: four walls.
  const testing::SyntheticScene room = testing::RectangularRoom(5.0, 4.0);
  std::mt19937_64 rng(1);
  const testing::SyntheticSensorOptions o;
  const Pose2 robot(1.5, 1.2, 20.0 * kDeg);
  const CalibrationView view =
      testing::RenderView(room, robot, NominalCameraInRobot(), Pose2(), o, rng);
  const std::vector<Eigen::Vector2d> points = ScanPointsInRobot(view.scan, Pose2());
  const std::vector<LineFit> lines = ExtractLines(points, LineFitOptions{}, 8);
  ASSERT_GE(lines.size(), 4u);
  // Each true wall (robot frame) is found within 0.3° and 1 cm.
  const double walls[4][2] = {
      {-90, 1.2}, {0, 3.5}, {90, 2.8}, {180, 1.5}};  // Normal angle (world), distance.
  for (const auto& w : walls) {
    bool found = false;
    for (const LineFit& l : lines) {
      const Line2 facing = l.line.FacingPoint(Eigen::Vector2d::Zero());
      // Facing the robot: the normal points from the wall to the robot.
      const double normal_world =
          std::atan2(-facing.normal.y(), -facing.normal.x()) + robot.theta();
      if (std::abs(NormalizeAngle(normal_world - w[0] * kDeg)) < 0.3 * kDeg &&
          std::abs(facing.offset - w[1]) < 0.01) {
        found = true;
        EXPECT_NEAR(l.rms, 0.01, 0.003);
        EXPECT_GT(l.Length(), 1.0);
        EXPECT_LT(std::sqrt(l.angle_variance), 0.1 * kDeg);
      }
    }
    EXPECT_TRUE(found) << "wall at " << w[0] << "°, " << w[1] << " m";
  }
}

TEST(LineFitTest, RejectsShortSegmentsAndBadOptions) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 50; ++i) p.emplace_back(1.0, 0.004 * i);  // 0.2 m long.
  EXPECT_THAT(FitLine(p, LineFitOptions{}),
              StatusIs(StatusCode::kNotFound, HasSubstr("min_length")));
  EXPECT_TRUE(ExtractLines(p, LineFitOptions{}, 4).empty());
  LineFitOptions bad;
  bad.iterations = 0;
  EXPECT_THAT(FitLine(p, bad), StatusIs(StatusCode::kInvalidArgument, HasSubstr("iterations")));
  LineFitOptions shorter;
  shorter.min_length = 0.1;
  const Result<LineFit> fit = FitLine(p, shorter);
  ASSERT_THAT(fit, IsOk());
  EXPECT_NEAR(std::abs(fit->line.normal.x()), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(fit->line.offset), 1.0, 1e-9);
}

}  // namespace
}  // namespace cartomatic::perception
