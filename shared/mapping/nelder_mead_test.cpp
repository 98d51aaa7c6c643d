#include "shared/mapping/nelder_mead.h"

#include <gmock/gmock.h>

namespace cartomatic::mapping {
namespace {

TEST(NelderMeadTest, MinimisesQuadraticBowl) {
  auto f = [](const Eigen::Vector3d& x) {
    return (x - Eigen::Vector3d(1, -2, 0.5)).squaredNorm() + 3.0;
  };
  NelderMeadOptions o;
  o.max_iterations = 500;
  o.value_tolerance = 1e-12;
  o.size_tolerance_ratio = 1e-5;
  const auto r =
      MinimizeNelderMead<3>(f, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.5), o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.value, 3.0, 1e-8);
  EXPECT_LT((r.x - Eigen::Vector3d(1, -2, 0.5)).norm(), 1e-3);
}

TEST(NelderMeadTest, MinimisesRosenbrock) {
  auto f = [](const Eigen::Vector2d& x) {
    return 100 * std::pow(x.y() - x.x() * x.x(), 2) + std::pow(1 - x.x(), 2);
  };
  NelderMeadOptions o;
  o.max_iterations = 2000;
  o.value_tolerance = 1e-14;
  o.size_tolerance_ratio = 1e-7;
  const auto r = MinimizeNelderMead<2>(f, Eigen::Vector2d(-1.2, 1.0), Eigen::Vector2d(0.1, 0.1), o);
  EXPECT_LT((r.x - Eigen::Vector2d(1, 1)).norm(), 1e-3);
}

TEST(NelderMeadTest, StopsAtIterationCap) {
  auto f = [](const Eigen::Vector2d& x) { return x.squaredNorm(); };
  NelderMeadOptions o;
  o.max_iterations = 5;
  const auto r = MinimizeNelderMead<2>(f, Eigen::Vector2d(10, 10), Eigen::Vector2d(0.01, 0.01), o);
  EXPECT_EQ(r.iterations, 5);
  EXPECT_FALSE(r.converged);
  EXPECT_LT(r.value, 200.0);  // It went downhill all the same.
}

}  // namespace
}  // namespace cartomatic::mapping
