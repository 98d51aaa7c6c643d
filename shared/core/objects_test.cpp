#include "shared/core/objects.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cartomatic {
namespace {

TEST(ObjectsTest, ClassIndexRoundTripsEveryNameAndRefusesOthers) {
  for (int k = 0; k < kNumObjectClasses; ++k) {
    EXPECT_EQ(ObjectClassIndex(kObjectClassNames[static_cast<size_t>(k)]), k);
  }
  EXPECT_EQ(ObjectClassIndex("sofa"), -1);
  EXPECT_EQ(ObjectClassIndex(""), -1);
  static_assert(ObjectClassIndex("ball") == 3);
}

TEST(ObjectsTest, BestClassIsTheMostProbableAndCentreMovesWithThePose) {
  ObjectDetection d;
  d.class_probabilities = {0.1F, 0.05F, 0.6F, 0.1F, 0.1F, 0.05F};
  EXPECT_EQ(d.best_class(), ObjectClassIndex("box"));
  d.robot_pose = Pose2(1.0, 2.0, M_PI / 2);
  d.footprint_centre = Eigen::Vector2d(1.0, 0.0);  // 1 m ahead of the robot.
  const Eigen::Vector2d c = d.MissionCentre();
  EXPECT_NEAR(c.x(), 1.0, 1e-12);
  EXPECT_NEAR(c.y(), 3.0, 1e-12);
}

}  // namespace
}  // namespace cartomatic
