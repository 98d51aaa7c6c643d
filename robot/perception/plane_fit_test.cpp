#include "robot/perception/plane_fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shared/testing/matchers.h"

namespace cartomatic::perception {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

// n points on the plane through `c` spanned by e1, e2 (half-sizes s1, s2),
// Gaussian noise sigma along the normal, plus `outliers` uniform in a box.
std::vector<Eigen::Vector3d> NoisyPlane(const Eigen::Vector3d& c, const Eigen::Vector3d& e1,
                                        const Eigen::Vector3d& e2, double s1, double s2, int n,
                                        double sigma, int outliers, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, sigma);
  const Eigen::Vector3d normal = e1.cross(e2).normalized();
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    p.push_back(c + s1 * uni(rng) * e1 + s2 * uni(rng) * e2 + noise(rng) * normal);
  }
  for (int i = 0; i < outliers; ++i)
    p.push_back(c + 2.0 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng)));
  return p;
}

TEST(PlaneFitTest, RecoversATiltedPlaneAmongOutliers) {
  const Eigen::Vector3d e1 = Eigen::Vector3d(1, 0, 0.1).normalized();
  const Eigen::Vector3d e2 = Eigen::Vector3d(0, 1, -0.05).normalized();
  const Eigen::Vector3d normal = e1.cross(e2).normalized();
  const Eigen::Vector3d c(0.3, -0.2, 1.5);
  const auto points = NoisyPlane(c, e1, e2, 1.0, 0.8, 3000, 0.005, 1500, 1);
  const Result<PlaneFit> fit = FitPlane(points, {}, PlaneFitOptions{});
  ASSERT_THAT(fit, IsOk());
  const double angle = std::acos(std::min(1.0, std::abs(fit->plane.normal.dot(normal))));
  EXPECT_LT(angle, 0.1 * kDeg);
  EXPECT_NEAR(std::abs(fit->plane.SignedDistance(c)), 0.0, 1e-3);
  // Inliers: the plane's points, and only the few outliers within 2 cm.
  EXPECT_GE(fit->inliers, 2950);
  EXPECT_LE(fit->inliers, 3100);
  EXPECT_NEAR(fit->rms, 0.005, 0.001);
  // The formal normal sigma is of the order of sigma / (extent sqrt(n)).
  EXPECT_GT(fit->NormalSigma(), 1e-5);
  EXPECT_LT(fit->NormalSigma(), 1e-3);
  EXPECT_GT(fit->conditioning, 0.6);
}

TEST(PlaneFitTest, CovarianceMatchesTheScatterOfRepeatedFits) {
  const Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();
  double sq = 0.0;
  double predicted = 0.0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    const auto points = NoisyPlane(Eigen::Vector3d::Zero(), e1, e2, 1.0, 1.0, 500, 0.01, 0,
                                   100 + static_cast<uint64_t>(t));
    const PlaneFit fit = FitPlaneLeastSquares(points, {});
    const Eigen::Vector3d n = fit.plane.normal.z() > 0 ? fit.plane.normal : -fit.plane.normal;
    sq += n.head<2>().squaredNorm();
    predicted += fit.normal_covariance.trace();
  }
  // Mean squared tilt against the mean predicted variance: within 35 %.
  EXPECT_NEAR(sq / trials, predicted / trials, 0.35 * predicted / trials);
}

TEST(PlaneFitTest, NearlyCollinearInliersAreIllConditioned) {
  const auto points = NoisyPlane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                 Eigen::Vector3d::UnitY(), 2.0, 0.01, 400, 0.001, 0, 3);
  const PlaneFit fit = FitPlaneLeastSquares(points, {});
  EXPECT_LT(fit.conditioning, 0.02);
}

TEST(PlaneFitTest, ConstraintSelectsTheFloorOverALargerWall) {
  std::vector<Eigen::Vector3d> points =
      NoisyPlane(Eigen::Vector3d(2, 0, 1), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 2.0,
                 1.0, 4000, 0.003, 0, 4);  // Wall x = 2.
  const auto floor = NoisyPlane(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::UnitX(),
                                Eigen::Vector3d::UnitY(), 1.0, 1.0, 1500, 0.003, 0, 5);
  points.insert(points.end(), floor.begin(), floor.end());
  PlaneFitOptions o;
  const Result<PlaneFit> any = FitPlane(points, {}, o);
  ASSERT_THAT(any, IsOk());
  EXPECT_GT(std::abs(any->plane.normal.x()), 0.99);
  o.constraint = NormalConstraint::kNearAxis;
  o.axis = Eigen::Vector3d::UnitZ();
  const Result<PlaneFit> near = FitPlane(points, {}, o);
  ASSERT_THAT(near, IsOk());
  EXPECT_GT(std::abs(near->plane.normal.z()), 0.9999);
  o.constraint = NormalConstraint::kPerpendicularAxis;
  const Result<PlaneFit> vertical = FitPlane(points, {}, o);
  ASSERT_THAT(vertical, IsOk());
  EXPECT_GT(std::abs(vertical->plane.normal.x()), 0.9999);
}

TEST(PlaneFitTest, ExtractPlanesFindsEachPlaneOnce) {
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 3; ++k) {
    const auto p = NoisyPlane(Eigen::Vector3d(k + 1.0, 0, 1), Eigen::Vector3d::UnitY(),
                              Eigen::Vector3d::UnitZ(), 0.5, 0.5, 1000 - 200 * k, 0.003, 0,
                              10 + static_cast<uint64_t>(k));
    points.insert(points.end(), p.begin(), p.end());
  }
  const std::vector<PlaneFit> planes = ExtractPlanes(points, {}, PlaneFitOptions{}, 5);
  ASSERT_EQ(planes.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const Plane3 p = planes[static_cast<size_t>(k)].plane.FacingPoint(Eigen::Vector3d::Zero());
    EXPECT_NEAR(p.offset, k + 1.0, 0.01);  // Largest first.
  }
}

TEST(PlaneFitTest, TooFewPointsOrNoPlaneIsNotFound) {
  std::vector<Eigen::Vector3d> few(10, Eigen::Vector3d::Zero());
  EXPECT_THAT(FitPlane(few, {}, PlaneFitOptions{}),
              StatusIs(StatusCode::kNotFound, HasSubstr("fewer than min_inliers")));
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<Eigen::Vector3d> cloud;
  for (int i = 0; i < 2000; ++i) cloud.emplace_back(uni(rng), uni(rng), uni(rng));
  PlaneFitOptions o;
  o.min_inliers = 500;
  EXPECT_THAT(FitPlane(cloud, {}, o), StatusIs(StatusCode::kNotFound, HasSubstr("no plane")));
  o.inlier_distance = 0.0;
  EXPECT_THAT(FitPlane(cloud, {}, o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("inlier_distance")));
  std::vector<double> weights(3, 1.0);
  EXPECT_THAT(FitPlane(cloud, weights, PlaneFitOptions{}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("weights")));
}

}  // namespace
}  // namespace cartomatic::perception
