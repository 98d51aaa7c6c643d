#include "robot/sim/geometry.h"

#include <gtest/gtest.h>

#include <numbers>

namespace cartomatic::sim {
namespace {

constexpr double kSide = 0.25;

TEST(SquaresOverlapTest, SeparatedTouchingAndOverlapping) {
  const Pose2 a(0.0, 0.0, 0.0);
  EXPECT_FALSE(SquaresOverlap(a, kSide, Pose2(0.30, 0.0, 0.0), kSide));
  EXPECT_FALSE(SquaresOverlap(a, kSide, Pose2(0.25, 0.0, 0.0), kSide));  // Touching.
  EXPECT_TRUE(SquaresOverlap(a, kSide, Pose2(0.24, 0.0, 0.0), kSide));
  EXPECT_TRUE(SquaresOverlap(a, kSide, Pose2(0.2, 0.2, 0.0), kSide));
}

TEST(SquaresOverlapTest, RotatedCornerReachesFurther) {
  const Pose2 a(0.0, 0.0, 0.0);
  // A 45° square reaches 0.177 m along x: at 0.29 m it overlaps, at 0.31 m not.
  EXPECT_TRUE(SquaresOverlap(a, kSide, Pose2(0.29, 0.0, std::numbers::pi / 4), kSide));
  EXPECT_FALSE(SquaresOverlap(a, kSide, Pose2(0.31, 0.0, std::numbers::pi / 4), kSide));
  // Diagonal neighbours whose corners would meet only if both were axis-aligned.
  EXPECT_FALSE(SquaresOverlap(a, kSide, Pose2(0.26, 0.26, 0.0), kSide));
}

TEST(SquareOverlapsBoxTest, AxisAlignedAndRotated) {
  const Eigen::Vector2d lo(0.2, -0.02), hi(0.24, 0.02);
  EXPECT_FALSE(SquareOverlapsBox(Pose2(0.0, 0.0, 0.0), kSide, lo, hi));
  EXPECT_TRUE(SquareOverlapsBox(Pose2(0.1, 0.0, 0.0), kSide, lo, hi));
  // Rotated by 45°, the corner reaches x = 0.177 + 0.03 = 0.207 > 0.2.
  EXPECT_TRUE(SquareOverlapsBox(Pose2(0.03, 0.0, std::numbers::pi / 4), kSide, lo, hi));
  EXPECT_FALSE(SquareOverlapsBox(Pose2(0.0, 0.0, std::numbers::pi / 4), kSide, lo, hi));
}

TEST(RaySquareDistanceTest, HitsNearFaceMissesAndInside) {
  const Pose2 body(2.0, 0.0, 0.0);
  const auto hit = RaySquareDistance(Eigen::Vector2d::Zero(), Eigen::Vector2d(1, 0), body, kSide);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(*hit, 2.0 - 0.125, 1e-12);
  EXPECT_FALSE(RaySquareDistance(Eigen::Vector2d::Zero(), Eigen::Vector2d(-1, 0), body, kSide));
  EXPECT_FALSE(RaySquareDistance(Eigen::Vector2d::Zero(), Eigen::Vector2d(0, 1), body, kSide));
  const auto inside =
      RaySquareDistance(Eigen::Vector2d(2.0, 0.05), Eigen::Vector2d(0, 1), body, kSide);
  ASSERT_TRUE(inside.has_value());
  EXPECT_EQ(*inside, 0.0);
}

TEST(RaySquareDistanceTest, RotatedBodyPresentsItsCorner) {
  const Pose2 body(2.0, 0.0, std::numbers::pi / 4);
  const auto hit = RaySquareDistance(Eigen::Vector2d::Zero(), Eigen::Vector2d(1, 0), body, kSide);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(*hit, 2.0 - CircumscribedRadius(kSide), 1e-12);
}

}  // namespace
}  // namespace cartomatic::sim
