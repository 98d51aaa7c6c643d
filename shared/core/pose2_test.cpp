#include "shared/core/pose2.h"

#include <gmock/gmock.h>

#include <numbers>
#include <random>

#include "shared/testing/matchers.h"

namespace cartomatic {
namespace {

using ::cartomatic::testing::IsNearly;
constexpr double kPi = std::numbers::pi;

TEST(NormalizeAngleTest, WrapsIntoHalfOpenRange) {
  EXPECT_NEAR(NormalizeAngle(0.0), 0.0, 1e-12);
  EXPECT_NEAR(NormalizeAngle(3 * kPi), -kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-kPi), -kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(kPi), -kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-7.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(2 * kPi + 0.1), 0.1, 1e-12);
}

TEST(Pose2Test, TransformsPoints) {
  const Pose2 t(1.0, 2.0, kPi / 2);
  const Eigen::Vector2d p = t * Eigen::Vector2d(1.0, 0.0);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 3.0, 1e-12);
}

TEST(Pose2Test, ComposeAppliesRightFirst) {
  const Pose2 a(1.0, 0.0, kPi / 2);
  const Pose2 b(2.0, 0.0, 0.0);
  // b moves 2 m along x of a's frame, which points along world y.
  EXPECT_THAT(a * b, IsNearly(Pose2(1.0, 2.0, kPi / 2), 1e-12));
  EXPECT_THAT(b * a, IsNearly(Pose2(3.0, 0.0, kPi / 2), 1e-12));
}

TEST(Pose2Test, InverseAndBetweenAreConsistent) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int k = 0; k < 200; ++k) {
    const Pose2 a(u(rng), u(rng), u(rng));
    const Pose2 b(u(rng), u(rng), u(rng));
    EXPECT_THAT(a * a.inverse(), IsNearly(Pose2::Identity(), 1e-9));
    EXPECT_THAT(a.inverse() * a, IsNearly(Pose2::Identity(), 1e-9));
    EXPECT_THAT(a * Between(a, b), IsNearly(b, 1e-9));
    const Eigen::Vector2d p(u(rng), u(rng));
    EXPECT_TRUE(((a.inverse() * (a * p)) - p).norm() < 1e-9);
  }
}

TEST(Pose2Test, MatcherRejectsFarPoses) {
  EXPECT_THAT(Pose2(0, 0, 0), ::testing::Not(IsNearly(Pose2(0.1, 0, 0), 0.05)));
  EXPECT_THAT(Pose2(0, 0, kPi - 0.01), IsNearly(Pose2(0, 0, -kPi + 0.01), 0.03));
}

}  // namespace
}  // namespace cartomatic
