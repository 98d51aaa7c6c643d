#include "robot/evaluation/surface_accuracy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace cartomatic::evaluation {
namespace {

// A floor z = 0 and a wall x = 3: the distance to the nearer.
double RoomDistance(const Eigen::Vector3d& p, double cap) {
  return std::min({std::abs(p.z()), std::abs(p.x() - 3.0), cap});
}

TEST(SurfaceAccuracyTest, SummarisesTheDistancesToTheTrueSurfaces) {
  std::vector<Eigen::Vector3f> points;
  // 90 points on the wall 1 cm off, 8 on the floor 4 cm up, 2 strays 3 m off (capped at 1 m).
  for (int i = 0; i < 90; ++i) points.emplace_back(3.01f, 0.1f * i, 1.0f);
  for (int i = 0; i < 8; ++i) points.emplace_back(1.0f, 0.1f * i, 0.04f);
  points.emplace_back(0.0f, 0.0f, 3.0f);
  points.emplace_back(0.0f, 1.0f, 3.0f);
  Result<SurfaceAccuracy> a = EvaluateSurfaceAccuracy(points, RoomDistance);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->points, 100u);
  EXPECT_NEAR(a->mean, (90 * 0.01 + 8 * 0.04 + 2 * 1.0) / 100, 1e-6);
  EXPECT_NEAR(a->median, 0.01, 1e-6);
  EXPECT_NEAR(a->p95, 0.04, 1e-6);
  EXPECT_NEAR(a->max, 1.0, 1e-9);
  EXPECT_NEAR(a->fraction_within, 0.98, 1e-9);
}

TEST(SurfaceAccuracyTest, RefusesNoPointsAndBadOptions) {
  EXPECT_EQ(EvaluateSurfaceAccuracy({}, RoomDistance).status().code(),
            StatusCode::kInvalidArgument);
  std::vector<Eigen::Vector3f> one = {Eigen::Vector3f(3, 0, 1)};
  SurfaceAccuracyOptions bad;
  bad.within = 2.0;  // Beyond the cap.
  EXPECT_EQ(EvaluateSurfaceAccuracy(one, RoomDistance, bad).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(CoveredFraction({}, one).status().code(), StatusCode::kInvalidArgument);
  std::vector<Eigen::Vector3d> sample = {Eigen::Vector3d(3, 0, 1)};
  EXPECT_EQ(CoveredFraction(sample, one, 0.0).status().code(), StatusCode::kInvalidArgument);
}

TEST(SurfaceAccuracyTest, CoveredFractionCountsSamplesWithAMapPointNearby) {
  // Wall samples every 5 cm over 2 m x 1 m; the map covers its left half, 2 cm off.
  std::vector<Eigen::Vector3d> samples;
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 40; ++i) {
    for (int k = 0; k < 20; ++k) {
      samples.emplace_back(3.0, 0.05 * i, 0.05 * k);
      if (i < 20) points.emplace_back(2.98f, 0.05f * i, 0.05f * k);
    }
  }
  Result<double> f = CoveredFraction(samples, points, 0.05);
  ASSERT_TRUE(f.ok());
  // The left half, and the column next to it (5.4 cm away: not covered).
  EXPECT_NEAR(*f, 0.5, 1e-9);
  EXPECT_EQ(*CoveredFraction(samples, {}, 0.05), 0.0);
}

}  // namespace
}  // namespace cartomatic::evaluation
