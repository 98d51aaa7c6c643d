#include "robot/planning/motion_primitives.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "shared/core/pose2.h"
#include "shared/testing/matchers.h"

namespace cartomatic::planning {
namespace {

using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

TEST(LatticeHeadingsTest, SixteenExactGridDirections) {
  std::set<std::pair<int, int>> vectors;
  for (int k = 0; k < kNumHeadings; ++k) {
    const std::array<int, 2> v = HeadingVector(k);
    vectors.insert({v[0], v[1]});
    EXPECT_NEAR(NormalizeAngle(HeadingAngle(k) - std::atan2(v[1], v[0])), 0.0, 1e-12);
    EXPECT_EQ(NearestHeading(HeadingAngle(k)), k);
    EXPECT_EQ(NearestHeading(HeadingAngle(k) + 0.05), k);
  }
  EXPECT_EQ(vectors.size(), 16u);
  EXPECT_EQ(HeadingVector(1), (std::array<int, 2>{2, 1}));
  EXPECT_EQ(HeadingVector(4), (std::array<int, 2>{0, 1}));
  EXPECT_EQ(HeadingVector(-1), HeadingVector(15));
}

TEST(MotionPrimitiveSetTest, EveryPrimitiveEndsExactlyOnItsLatticeState) {
  const LatticeOptions options;
  const MotionPrimitiveSet set = MotionPrimitiveSet::Build(options);
  ASSERT_FALSE(set.all().empty());
  for (const MotionPrimitive& p : set.all()) {
    ASSERT_FALSE(p.samples.empty());
    const PrimitiveSample& last = p.samples.back();
    EXPECT_DOUBLE_EQ(last.x, p.dx * options.resolution);
    EXPECT_DOUBLE_EQ(last.y, p.dy * options.resolution);
    EXPECT_DOUBLE_EQ(last.theta, HeadingAngle(p.end_heading));
    EXPECT_DOUBLE_EQ(last.t, p.duration);
    EXPECT_NEAR(last.v, set.speed(p.end_speed), 1e-9);
    EXPECT_GT(p.duration, 0.0);
  }
}

TEST(MotionPrimitiveSetTest, SamplesRespectTrackSpeedAccelerationAndSpacing) {
  const LatticeOptions options;
  const DriveLimits& limits = options.limits;
  const MotionPrimitiveSet set = MotionPrimitiveSet::Build(options);
  for (const MotionPrimitive& p : set.all()) {
    double x = 0.0, y = 0.0, theta = HeadingAngle(p.start_heading), t = 0.0;
    double v = set.speed(p.start_speed);
    for (const PrimitiveSample& s : p.samples) {
      const double dt = s.t - t;
      ASSERT_GT(dt, 0.0);
      EXPECT_LE(TrackSpeedFor(s.v, s.w, limits), limits.max_track_speed + 1e-9);
      EXPECT_LE(std::abs(s.v - v) / dt, limits.max_track_acceleration + 1e-6);
      // Kinematically consistent: constant acceleration and yaw rate between samples.
      const double moved = std::hypot(s.x - x, s.y - y);
      EXPECT_NEAR(moved, 0.5 * (s.v + v) * dt, 1e-3 * options.sample_spacing);
      EXPECT_NEAR(NormalizeAngle(s.theta - theta), s.w * dt, 1e-6);
      // No footprint point moves more than the sample spacing.
      EXPECT_LE(moved + options.footprint_radius * std::abs(NormalizeAngle(s.theta - theta)),
                options.sample_spacing * (1.0 + 1e-6));
      x = s.x, y = s.y, theta = s.theta, t = s.t, v = s.v;
    }
  }
}

TEST(MotionPrimitiveSetTest, TurnsInPlaceOnlyAtRestAndArcsWithinTheTrackLimit) {
  const MotionPrimitiveSet set = MotionPrimitiveSet::Build({});
  int turns = 0, arcs = 0;
  for (const MotionPrimitive& p : set.all()) {
    if (p.kind == MotionPrimitive::Kind::kTurnInPlace) {
      ++turns;
      EXPECT_EQ(p.start_speed, 0);
      EXPECT_EQ(p.end_speed, 0);
      EXPECT_EQ(p.dx, 0);
      EXPECT_EQ(p.dy, 0);
    }
    if (p.kind == MotionPrimitive::Kind::kArc) ++arcs;
  }
  EXPECT_EQ(turns, 2 * kNumHeadings);
  EXPECT_GT(arcs, 0);
  // Every state can move on, and the robot can start and stop.
  for (int k = 0; k < kNumHeadings; ++k) {
    for (int s = 0; s < set.num_speeds(); ++s) EXPECT_FALSE(set.From(k, s).empty());
  }
}

TEST(MotionPrimitiveSetTest, QuarterTurnSymmetric) {
  const MotionPrimitiveSet set = MotionPrimitiveSet::Build({});
  for (int k = 0; k < 4; ++k) {
    for (int s = 0; s < set.num_speeds(); ++s) {
      const auto a = set.From(k, s);
      const auto b = set.From(k + 4, s);
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) {
        const MotionPrimitive& p = set.primitive(a[i]);
        const MotionPrimitive& q = set.primitive(b[i]);
        EXPECT_EQ(q.dx, -p.dy);
        EXPECT_EQ(q.dy, p.dx);
        EXPECT_NEAR(q.duration, p.duration, 1e-12);
      }
    }
  }
}

TEST(ValidateLatticeOptionsTest, RejectsUnusableSpeeds) {
  EXPECT_TRUE(ValidateLatticeOptions({}).ok());
  LatticeOptions o;
  o.speeds = {0.1, 0.3};
  EXPECT_THAT(ValidateLatticeOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("0")));
  o.speeds = {0.0, 0.6};
  EXPECT_THAT(ValidateLatticeOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("")));
  o.speeds = {0.0, 0.5};  // 0 -> 0.5 m/s needs 0.125 m at 1 m/s².
  EXPECT_THAT(ValidateLatticeOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("acceleration limit")));
  o = LatticeOptions();
  o.turn_in_place_rate = 10.0;
  EXPECT_THAT(ValidateLatticeOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("turn-in-place")));
}

}  // namespace
}  // namespace cartomatic::planning
