#include "robot/slam/weak_direction.h"

#include <gmock/gmock.h>

#include <cmath>

#include "shared/mapping/mapping_test_util.h"
#include "shared/mapping/nelder_mead_scan_matcher.h"

namespace cartomatic::slam {
namespace {

using mapping::testing::EndPoints;
using mapping::testing::PerfectScan;

// A 2 m wide corridor along the direction `angle`, 28 m long: its ends are
// beyond the kRange of the scans from its middle.
constexpr double kRange = 10.0;
Grid2D<uint8_t> Corridor(double angle) {
  Grid2D<uint8_t> walls(MapLimits(0.05, Eigen::Vector2d(-15, -15), 600, 600), 0);
  const Eigen::Vector2d axis(std::cos(angle), std::sin(angle)), across(-axis.y(), axis.x());
  for (double s = -14; s <= 14; s += 0.01) {
    for (double side : {-1.0, 1.0}) {
      const CellIndex c = walls.limits().WorldToCell(s * axis + side * 1.0 * across);
      if (walls.Contains(c)) walls.at(c) = 1;
    }
  }
  return walls;
}

TEST(WeakDirectionTest, TheCorridorAxisIsTheWeakOne) {
  for (const double angle : {0.0, 0.6, 1.9}) {
    const Grid2D<uint8_t> walls = Corridor(angle);
    const RayCaster caster{Grid2D<uint8_t>(walls)};
    const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
    const Pose2 pose(0.0, 0.0, angle + 0.3);
    const auto points = EndPoints(PerfectScan(caster, pose, 0.0, 541, kRange));
    const TranslationCurvature c = MeasureTranslationCurvature(map, points, pose, 0.3, 0.1);
    EXPECT_NEAR(std::abs(c.weak_axis.dot(Eigen::Vector2d(std::cos(angle), std::sin(angle)))), 1.0,
                0.01)
        << "corridor at " << angle;
    EXPECT_LT(c.weak, 0.05 * c.strong);
  }
}

TEST(WeakDirectionTest, HoldKeepsThePredictionAlongTheAxisOnly) {
  TranslationCurvature c;
  c.weak_axis = Eigen::Vector2d(1, 1).normalized();
  const Pose2 held = HoldPredictionAlongWeakAxis(Pose2(1.0, 0.0, 0.3), Pose2(2.0, 2.0, 0.1), c);
  // The matched point's offset across the axis (1, -1)/sqrt(2) stays; along it, the prediction's.
  EXPECT_NEAR(held.x(), 2.5, 1e-12);
  EXPECT_NEAR(held.y(), 1.5, 1e-12);
  EXPECT_NEAR(held.theta(), 0.3, 1e-12);
}

// A low-confidence match in the corridor, from an odometry prediction 0.2 m
// ahead along the axis and 5 cm off across it: the held pose keeps the
// prediction's position along the corridor and the walls' across it.
TEST(WeakDirectionTest, AFlatMatchKeepsTheOdometryAlongTheCorridor) {
  const double angle = 0.6;
  const Eigen::Vector2d axis(std::cos(angle), std::sin(angle)), across(-axis.y(), axis.x());
  const Grid2D<uint8_t> walls = Corridor(angle);
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
  const Pose2 truth(Eigen::Vector2d(0.0, 0.0), angle);
  const Pose2 predicted(0.2 * axis + 0.05 * across, angle + 0.02);
  const auto points = EndPoints(PerfectScan(caster, truth, 0.0, 541, kRange));
  const mapping::ScanMatchResult match = mapping::MatchScan(map, points, predicted);
  ASSERT_TRUE(match.low_confidence);
  const TranslationCurvature c = MeasureTranslationCurvature(map, points, match.pose, 0.3, 0.1);
  const Pose2 held = HoldPredictionAlongWeakAxis(match.pose, predicted, c);
  EXPECT_NEAR(held.translation().dot(axis), 0.2, 0.005);
  EXPECT_NEAR(held.translation().dot(across), 0.0, 0.03);  // Half a cell: rays end on cell faces.
  EXPECT_NEAR(held.theta(), angle, DegToRad(0.5));
}

}  // namespace
}  // namespace cartomatic::slam
