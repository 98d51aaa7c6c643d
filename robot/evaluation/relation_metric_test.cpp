#include "robot/evaluation/relation_metric.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "shared/testing/matchers.h"

namespace cartomatic::evaluation {
namespace {

using ::cartomatic::testing::IsNearly;
using ::testing::Optional;

constexpr double kDt = 0.25;  // Seconds between poses.

// A wiggly 60-pose path (curves both ways, some turning on the spot), 0.25 s
// apart starting at a CARMEN-sized timestamp, so that rounding at 1e9 s shows.
std::vector<TimedPose> WigglyTrajectory(double t0 = 1134864629.895182) {
  std::vector<TimedPose> trajectory;
  Pose2 pose(2.0, -1.0, 0.3);
  for (int k = 0; k < 60; ++k) {
    trajectory.push_back({.t = t0 + k * kDt, .pose = pose});
    const double step = (k % 10 == 7) ? 0.0 : 0.3;
    pose = pose * Pose2(step, 0.02 * std::sin(k), 0.25 * std::sin(0.3 * k));
  }
  return trajectory;
}

// Relations from the trajectory's own geometry: every pose to the next one, to
// the one 3 later, and some long spans (> 5 s) back to earlier poses.
std::vector<Relation> ExactRelations(const std::vector<TimedPose>& trajectory) {
  std::vector<Relation> relations;
  auto add = [&](size_t i, size_t j) {
    relations.push_back({.t1 = trajectory[i].t,
                         .t2 = trajectory[j].t,
                         .delta = Between(trajectory[i].pose, trajectory[j].pose)});
  };
  for (size_t i = 0; i + 1 < trajectory.size(); ++i) add(i, i + 1);
  for (size_t i = 0; i + 3 < trajectory.size(); i += 2) add(i, i + 3);
  for (size_t i = 0; i + 40 < trajectory.size(); i += 5) add(i + 40, i);  // t2 < t1 on purpose.
  return relations;
}

// The index of the pose at time t of a WigglyTrajectory.
size_t IndexOf(const std::vector<TimedPose>& trajectory, double t) {
  return static_cast<size_t>(std::lround((t - trajectory[0].t) / kDt));
}

double Length(const Relation& r) { return r.delta.translation().norm(); }

TEST(PoseAtTest, NearestPoseWithinTolerance) {
  const std::vector<TimedPose> trajectory = {
      {.t = 10.0, .pose = Pose2(1, 0, 0)},
      {.t = 10.2, .pose = Pose2(2, 0, 0)},
      {.t = 10.4, .pose = Pose2(3, 0, 0)},
  };
  EXPECT_THAT(PoseAt(trajectory, 10.2, 1e-3), Optional(IsNearly(Pose2(2, 0, 0), 0.0)));
  EXPECT_THAT(PoseAt(trajectory, 10.2009, 1e-3), Optional(IsNearly(Pose2(2, 0, 0), 0.0)));
  EXPECT_THAT(PoseAt(trajectory, 10.1995, 1e-3), Optional(IsNearly(Pose2(2, 0, 0), 0.0)));
  EXPECT_THAT(PoseAt(trajectory, 9.9995, 1e-3), Optional(IsNearly(Pose2(1, 0, 0), 0.0)));
  EXPECT_THAT(PoseAt(trajectory, 10.4008, 1e-3), Optional(IsNearly(Pose2(3, 0, 0), 0.0)));
  EXPECT_EQ(PoseAt(trajectory, 10.202, 1e-3), std::nullopt);
  EXPECT_EQ(PoseAt(trajectory, 10.1, 1e-3), std::nullopt);  // Between scans: no interpolation.
  EXPECT_EQ(PoseAt(trajectory, 9.0, 1e-3), std::nullopt);
  EXPECT_EQ(PoseAt(trajectory, 11.0, 1e-3), std::nullopt);
  EXPECT_EQ(PoseAt({}, 10.0, 1e-3), std::nullopt);
  // The nearest of two candidates wins, whichever side it is on.
  EXPECT_THAT(PoseAt(trajectory, 10.11, 0.1), Optional(IsNearly(Pose2(2, 0, 0), 0.0)));
  EXPECT_THAT(PoseAt(trajectory, 10.09, 0.1), Optional(IsNearly(Pose2(1, 0, 0), 0.0)));
}

TEST(EvaluateTest, ExactTrajectoryScoresZero) {
  const std::vector<TimedPose> trajectory = WigglyTrajectory();
  const std::vector<Relation> relations = ExactRelations(trajectory);
  const RelationErrors result = Evaluate(trajectory, relations);
  EXPECT_TRUE(result.unmatched.empty());
  EXPECT_EQ(result.all.n, relations.size());
  EXPECT_EQ(result.errors.size(), relations.size());
  EXPECT_LT(result.all.translation_m.max, 1e-9);
  EXPECT_LT(result.all.rotation_deg.max, 1e-9);
}

TEST(EvaluateTest, WholeTrajectoryMovedOrRotatedScoresZero) {
  // The metric uses relative poses only: no alignment step is needed.
  const std::vector<TimedPose> truth = WigglyTrajectory();
  const std::vector<Relation> relations = ExactRelations(truth);
  for (const Pose2& frame : {Pose2(0, 0, 0.7), Pose2(10, -3, 0), Pose2(-5, 40, -2.9)}) {
    std::vector<TimedPose> moved = truth;
    for (TimedPose& p : moved) p.pose = frame * p.pose;
    const RelationErrors result = Evaluate(moved, relations);
    EXPECT_EQ(result.all.n, relations.size());
    EXPECT_LT(result.all.translation_m.max, 1e-9) << frame.DebugString();
    EXPECT_LT(result.all.rotation_deg.max, 1e-9) << frame.DebugString();
  }
}

TEST(EvaluateTest, OnePercentScaleErrorIsOnePercentOfEachRelation) {
  const std::vector<TimedPose> truth = WigglyTrajectory();
  const std::vector<Relation> relations = ExactRelations(truth);
  std::vector<TimedPose> scaled = truth;
  for (TimedPose& p : scaled) p.pose = Pose2(1.01 * p.pose.translation(), p.pose.theta());
  const RelationErrors result = Evaluate(scaled, relations);
  ASSERT_EQ(result.errors.size(), relations.size());
  double sum = 0.0;
  for (const RelationError& e : result.errors) {
    const double expected = 0.01 * Length(relations[e.index]);
    EXPECT_NEAR(e.translation, expected, 1e-9) << "relation " << e.index;
    EXPECT_NEAR(e.rotation, 0.0, 1e-12) << "relation " << e.index;
    sum += expected;
  }
  EXPECT_NEAR(result.all.translation_m.mean, sum / relations.size(), 1e-9);
}

TEST(EvaluateTest, YawJumpAtTimeTIsExactlyTheRotationalErrorOfRelationsSpanningT) {
  // After time T the whole rest of the trajectory is rotated by alpha about
  // the position at T (a heading error that odometry then carries along).
  const std::vector<TimedPose> truth = WigglyTrajectory();
  const std::vector<Relation> relations = ExactRelations(truth);
  const size_t k_jump = 25;
  const double t_jump = truth[k_jump].t;
  const double alpha = DegToRad(3.0);
  const Eigen::Vector2d c = truth[k_jump].pose.translation();
  const Pose2 jump = Pose2(c, 0.0) * Pose2(0, 0, alpha) * Pose2(-c, 0.0);
  std::vector<TimedPose> estimate = truth;
  for (TimedPose& p : estimate) {
    if (p.t >= t_jump) p.pose = jump * p.pose;
  }
  const RelationErrors result = Evaluate(estimate, relations);
  ASSERT_EQ(result.errors.size(), relations.size());
  int spanning = 0;
  for (const RelationError& e : result.errors) {
    const Relation& r = relations[e.index];
    const bool spans = (std::min(r.t1, r.t2) < t_jump) != (std::max(r.t1, r.t2) < t_jump);
    if (spans) {
      ++spanning;
      EXPECT_NEAR(e.rotation, alpha, 1e-9) << "relation " << e.index;
      // Seen from the pose at t1, the pose at t2 turned by alpha about c (forwards
      // and backwards relations alike): a chord of a circle of radius |p2 - c|.
      const Eigen::Vector2d p2 = truth[IndexOf(truth, r.t2)].pose.translation();
      EXPECT_NEAR(e.translation, 2.0 * std::sin(alpha / 2) * (p2 - c).norm(), 1e-9)
          << "relation " << e.index;
    } else {
      EXPECT_NEAR(e.rotation, 0.0, 1e-9) << "relation " << e.index;
      EXPECT_NEAR(e.translation, 0.0, 1e-9) << "relation " << e.index;
    }
  }
  EXPECT_GT(spanning, 5);
  EXPECT_NEAR(result.all.rotation_deg.max, 3.0, 1e-7);
}

TEST(EvaluateTest, RotationalErrorIsNormalisedAcrossPlusMinusPi) {
  const std::vector<TimedPose> trajectory = {{.t = 1.0, .pose = Pose2(0, 0, 0)},
                                             {.t = 2.0, .pose = Pose2(1, 0, -3.13)}};
  const std::vector<Relation> relations = {{.t1 = 1.0, .t2 = 2.0, .delta = Pose2(1, 0, 3.13)}};
  const RelationErrors result = Evaluate(trajectory, relations);
  ASSERT_EQ(result.errors.size(), 1u);
  EXPECT_NEAR(result.errors[0].rotation, 2.0 * std::numbers::pi - 6.26, 1e-12);
}

TEST(EvaluateTest, StatisticsOfKnownErrorsSplitIntoLocalAndLoop) {
  // Perturb the ground truth of chosen relations so that e = (a, 0, b) exactly.
  // Small timestamps, so that spans such as 5 s are exact in double.
  const std::vector<TimedPose> trajectory = WigglyTrajectory(100.0);
  const double t0 = trajectory[0].t;
  struct Case {
    size_t i, j;
    double a, b_deg;
  };
  // 4.75 s and 5.0 s: the threshold is inclusive for loops.
  const std::vector<Case> cases = {{0, 1, 0.1, 1.0},  {3, 10, 0.2, 2.0},  {30, 49, 0.3, 3.0},
                                   {0, 20, 0.4, 4.0}, {50, 10, 0.6, 8.0}, {2, 58, 0.8, 0.0}};
  std::vector<Relation> relations;
  for (const Case& c : cases) {
    const Pose2 truth = Between(trajectory[c.i].pose, trajectory[c.j].pose);
    relations.push_back({.t1 = t0 + c.i * kDt,
                         .t2 = t0 + c.j * kDt,
                         .delta = truth * Pose2(c.a, 0.0, DegToRad(c.b_deg)).inverse()});
  }
  const RelationErrors result = Evaluate(trajectory, relations);
  ASSERT_TRUE(result.unmatched.empty());
  for (const RelationError& e : result.errors) {
    EXPECT_NEAR(e.translation, cases[e.index].a, 1e-9);
    EXPECT_NEAR(RadToDeg(e.rotation), cases[e.index].b_deg, 1e-7);
  }
  EXPECT_EQ(result.local.n, 3u);  // 0.25 s, 1.75 s, 4.75 s.
  EXPECT_NEAR(result.local.translation_m.mean, 0.2, 1e-9);
  EXPECT_NEAR(result.local.translation_m.std, std::sqrt(2.0 / 3.0) * 0.1, 1e-9);
  EXPECT_NEAR(result.local.translation_m.max, 0.3, 1e-9);
  EXPECT_NEAR(result.local.rotation_deg.mean, 2.0, 1e-7);
  EXPECT_NEAR(result.local.rotation_deg.max, 3.0, 1e-7);
  EXPECT_EQ(result.loop.n, 3u);  // 5 s, 10 s backwards, 14 s.
  EXPECT_NEAR(result.loop.translation_m.mean, 0.6, 1e-9);
  EXPECT_NEAR(result.loop.translation_m.max, 0.8, 1e-9);
  EXPECT_NEAR(result.loop.rotation_deg.mean, 4.0, 1e-7);
  EXPECT_NEAR(result.loop.rotation_deg.std, std::sqrt(32.0 / 3.0), 1e-7);
  EXPECT_EQ(result.all.n, 6u);
  EXPECT_NEAR(result.all.translation_m.mean, 2.4 / 6.0, 1e-9);
  EXPECT_NEAR(result.all.rotation_deg.max, 8.0, 1e-7);
  EXPECT_FALSE(result.errors[2].loop);
  EXPECT_TRUE(result.errors[3].loop);

  // A different threshold moves the 4.75 s relation into the loop set.
  const RelationErrors strict = Evaluate(trajectory, relations, {.loop_min_dt = 4.0});
  EXPECT_EQ(strict.local.n, 2u);
  EXPECT_EQ(strict.loop.n, 4u);
}

TEST(EvaluateTest, UnmatchedTimestampsAreCountedNotDropped) {
  const std::vector<TimedPose> trajectory = WigglyTrajectory();
  std::vector<Relation> relations = ExactRelations(trajectory);
  relations[3].t1 += 0.002;   // 2 ms off: no pose.
  relations[7].t2 -= 0.0015;  // 1.5 ms off.
  relations[9].t1 += 0.5 * kDt;
  relations[9].t2 = trajectory.back().t + 1.0;  // After the end.
  relations[11].t1 += 0.0009;                   // 0.9 ms: still the same scan.
  const RelationErrors result = Evaluate(trajectory, relations);
  ASSERT_EQ(result.unmatched.size(), 3u);
  EXPECT_EQ(result.unmatched[0].index, 3u);
  EXPECT_TRUE(result.unmatched[0].t1_missing);
  EXPECT_FALSE(result.unmatched[0].t2_missing);
  EXPECT_EQ(result.unmatched[1].index, 7u);
  EXPECT_FALSE(result.unmatched[1].t1_missing);
  EXPECT_TRUE(result.unmatched[1].t2_missing);
  EXPECT_EQ(result.unmatched[2].index, 9u);
  EXPECT_TRUE(result.unmatched[2].t1_missing && result.unmatched[2].t2_missing);
  EXPECT_EQ(result.all.n + result.unmatched.size(), relations.size());
  EXPECT_LT(result.all.translation_m.max, 1e-9);

  // A wider tolerance matches the 1.5 ms one; an empty trajectory matches none.
  EXPECT_EQ(Evaluate(trajectory, relations, {.match_tolerance = 0.0016}).unmatched.size(), 2u);
  const RelationErrors none = Evaluate({}, relations);
  EXPECT_EQ(none.unmatched.size(), relations.size());
  EXPECT_EQ(none.all.n, 0u);
  EXPECT_EQ(none.all.translation_m.mean, 0.0);
}

TEST(EvaluateTest, TrajectoryOrderDoesNotMatter) {
  const std::vector<TimedPose> truth = WigglyTrajectory();
  const std::vector<Relation> relations = ExactRelations(truth);
  std::vector<TimedPose> noisy = truth;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (TimedPose& p : noisy) {
    p.pose = p.pose * Pose2(noise(rng), noise(rng), noise(rng));
  }
  std::vector<TimedPose> shuffled = noisy;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const RelationErrors a = Evaluate(noisy, relations);
  const RelationErrors b = Evaluate(shuffled, relations);
  EXPECT_GT(a.all.translation_m.mean, 0.01);
  EXPECT_DOUBLE_EQ(a.all.translation_m.mean, b.all.translation_m.mean);
  EXPECT_DOUBLE_EQ(a.all.rotation_deg.std, b.all.rotation_deg.std);
}

}  // namespace
}  // namespace cartomatic::evaluation
