#include "robot/evaluation/reference_relations.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "shared/testing/matchers.h"

namespace cartomatic::evaluation {
namespace {

using ::cartomatic::testing::IsNearly;
using ::testing::ElementsAre;
using ::testing::IsEmpty;

// Poses along +x, `step` metres apart, one per second.
std::vector<TimedPose> Straight(int n, double step) {
  std::vector<TimedPose> poses;
  for (int k = 0; k < n; ++k) poses.push_back({.t = 1.0 * k, .pose = Pose2(k * step, 0.0, 0.0)});
  return poses;
}

TEST(PathLengthsTest, SumsStraightSegmentsAndIgnoresTurningOnTheSpot) {
  const std::vector<TimedPose> square = {
      {.t = 0, .pose = Pose2(0, 0, 0)},     {.t = 1, .pose = Pose2(2, 0, 0)},
      {.t = 2, .pose = Pose2(2, 0, 1.57)},  {.t = 3, .pose = Pose2(2, 2, 1.57)},
      {.t = 4, .pose = Pose2(-1, -2, 3.0)},
  };
  const std::vector<double> s = PathLengths(square);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_DOUBLE_EQ(s[0], 0.0);
  EXPECT_DOUBLE_EQ(s[1], 2.0);
  EXPECT_DOUBLE_EQ(s[2], 2.0);
  EXPECT_DOUBLE_EQ(s[3], 4.0);
  EXPECT_DOUBLE_EQ(s[4], 9.0);
  EXPECT_THAT(PathLengths({}), IsEmpty());
}

TEST(RelationsFromReferenceTest, PairsEachPoseWithThePoseNearestDAlongThePath) {
  // 0.3 m steps: "1 m" is 3 steps (0.9 m, nearer than 1.2 m), "5 m" 17 steps
  // (5.1 m, nearer than 4.8 m).
  const std::vector<TimedPose> line = Straight(30, 0.3);
  const std::vector<Relation> one = RelationsFromReference(line, 1.0);
  ASSERT_EQ(one.size(), 26u);  // Poses 26-29 have less than 1 m left.
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_DOUBLE_EQ(one[i].t1, static_cast<double>(i));
    EXPECT_DOUBLE_EQ(one[i].t2, static_cast<double>(i + 3));
    EXPECT_THAT(one[i].delta, IsNearly(Pose2(0.9, 0, 0), 1e-12));
  }
  const std::vector<Relation> five = RelationsFromReference(line, 5.0);
  ASSERT_EQ(five.size(), 13u);
  EXPECT_DOUBLE_EQ(five.front().t2 - five.front().t1, 17.0);
  EXPECT_THAT(five.back().delta, IsNearly(Pose2(5.1, 0, 0), 1e-12));

  // Exactly d apart is taken; an exact tie goes to the farther pose.
  const std::vector<Relation> exact = RelationsFromReference(Straight(5, 0.5), 1.0);
  ASSERT_EQ(exact.size(), 3u);
  EXPECT_DOUBLE_EQ(exact[0].t2, 2.0);
  const std::vector<Relation> tie = RelationsFromReference(Straight(6, 0.25), 0.875);
  ASSERT_EQ(tie.size(), 2u);
  EXPECT_DOUBLE_EQ(tie[0].t2, 4.0);  // 1.0 m rather than 0.75 m.

  // A step longer than d pairs neighbours; a path shorter than d gives nothing.
  const std::vector<Relation> coarse = RelationsFromReference(Straight(4, 3.0), 1.0);
  ASSERT_EQ(coarse.size(), 3u);
  EXPECT_DOUBLE_EQ(coarse[2].t2, 3.0);
  EXPECT_THAT(RelationsFromReference(Straight(4, 0.3), 1.0), IsEmpty());
  EXPECT_THAT(RelationsFromReference({}, 1.0), IsEmpty());
}

TEST(RelationsFromReferenceTest, StopsAndCornersFollowThePathNotTheStraightLine) {
  // Stand still for three poses, then go round a corner.
  const std::vector<TimedPose> path = {
      {.t = 0, .pose = Pose2(0, 0, 0)},        {.t = 1, .pose = Pose2(0, 0, 0)},
      {.t = 2, .pose = Pose2(0, 0, 0.5)},      {.t = 3, .pose = Pose2(0.6, 0, 0)},
      {.t = 4, .pose = Pose2(0.6, 0.6, 1.57)}, {.t = 5, .pose = Pose2(0.6, 1.2, 1.57)},
  };
  const std::vector<Relation> one = RelationsFromReference(path, 1.0);
  std::vector<double> t2;
  for (const Relation& r : one) t2.push_back(r.t2);
  // Poses 0-2 (s = 0) reach s >= 1 at pose 4 (s = 1.2); pose 3 (s = 0.6) at pose 5 (s = 1.8).
  EXPECT_THAT(t2, ElementsAre(4.0, 4.0, 4.0, 5.0));
  // 1.2 m of path, 0.85 m as the crow flies.
  EXPECT_THAT(one[0].delta, IsNearly(Pose2(0.6, 0.6, 1.57), 1e-12));
  EXPECT_THAT(one[2].delta, IsNearly(Between(Pose2(0, 0, 0.5), Pose2(0.6, 0.6, 1.57)), 1e-12));
}

TEST(RelationsFromReferenceTest, TheReferenceItselfScoresZero) {
  std::vector<TimedPose> path;
  Pose2 pose(3, 4, 1.0);
  for (int k = 0; k < 200; ++k) {
    path.push_back({.t = 50.0 + 0.2 * k, .pose = pose});
    pose = pose * Pose2(0.15, 0.0, 0.1 * std::sin(0.05 * k));
  }
  for (double d : kReferenceDistances) {
    const std::vector<Relation> relations = RelationsFromReference(path, d);
    ASSERT_FALSE(relations.empty());
    const RelationErrors result = Evaluate(path, relations);
    EXPECT_EQ(result.all.n, relations.size());
    EXPECT_TRUE(result.unmatched.empty());
    EXPECT_LT(result.all.translation_m.max, 1e-9);
    EXPECT_LT(result.all.rotation_deg.max, 1e-9);
  }
}

}  // namespace
}  // namespace cartomatic::evaluation
