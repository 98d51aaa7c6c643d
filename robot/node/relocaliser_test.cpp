#include "robot/node/relocaliser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "robot/slam/slam_o_matic.h"
#include "shared/mapping/mapping_test_util.h"

namespace cartomatic::node {
namespace {

using mapping::testing::EndPoints;
using mapping::testing::PerfectScan;
using mapping::testing::Room;

// The own map of a robot that looked around the 8 x 6 m room from a few poses.
class RelocaliserTest : public ::testing::Test {
 protected:
  RelocaliserTest()
      : caster_(Grid2D<uint8_t>(Room())), slam_(slam::SlamOptions{}, Pose2(2.5, 3.0, 0.0)) {
    double t = 0.0;
    for (const Pose2& p : {Pose2(2.5, 3.0, 0.0), Pose2(3.0, 3.0, 0.3), Pose2(3.5, 2.8, 1.0),
                           Pose2(4.0, 2.5, 2.0), Pose2(4.5, 2.5, 3.0), Pose2(5.0, 2.5, -2.0)}) {
      slam_.Relocalise(p, TimeFromSeconds(t), std::nullopt);  // Perfect poses: map only.
      slam_.AddScan(PerfectScan(caster_, p, t += 6.0));
    }
  }
  std::vector<Eigen::Vector2f> PointsAt(const Pose2& p) const {
    return slam_.ScanPoints(PerfectScan(caster_, p, 0.0));
  }
  RayCaster caster_;
  slam::SlamOMatic slam_;
};

TEST_F(RelocaliserTest, WindowGrowsWithTheTimeLostUpToItsBound) {
  RelocaliserOptions o;
  Relocaliser r(o, mapping::ScanMatcherOptions{});
  r.Start(Pose2(), TimeFromSeconds(10.0));
  EXPECT_DOUBLE_EQ(r.Window(TimeFromSeconds(10.0)), o.initial_window);
  EXPECT_DOUBLE_EQ(r.Window(TimeFromSeconds(12.0)), o.initial_window + 2.0 * o.window_growth);
  EXPECT_DOUBLE_EQ(r.Window(TimeFromSeconds(1000.0)), o.max_window);
}

TEST_F(RelocaliserTest, FindsAKidnappedRobotOnceTheWindowReachesItAndConfirmsIt) {
  const Pose2 last_good(3.0, 3.0, 0.3);
  const Pose2 truth(5.2, 1.8, 2.6);  // 2.5 m and 132° away: outside the first window.
  Relocaliser r(RelocaliserOptions{}, mapping::ScanMatcherOptions{});
  r.Start(last_good, TimeFromSeconds(0.0));
  const std::vector<Eigen::Vector2f> points = PointsAt(truth);
  std::optional<RelocalisationStep> accepted;
  double accepted_at = 0.0;
  for (int k = 0; k < 400 && !accepted; ++k) {  // 10 s at 40 Hz, the robot standing still.
    const RelocalisationStep s = r.OnScan(TimeFromSeconds(0.025 * k), points, slam_.grid(),
                                          slam_.distance_map(), Pose2(1.0, 2.0, 0.5));
    if (s.accepted) {
      accepted = s;
      accepted_at = 0.025 * k;
    }
  }
  ASSERT_TRUE(accepted.has_value());
  std::printf("accepted %s after %.2f s: score %.3f, near %.2f of known, %.2f of all\n",
              accepted->pose.DebugString().c_str(), accepted_at, accepted->score,
              accepted->near_fraction, accepted->near_all);
  EXPECT_FALSE(r.active());
  EXPECT_LT((accepted->pose.translation() - truth.translation()).norm(), 0.05);
  EXPECT_LT(std::abs(NormalizeAngle(accepted->pose.theta() - truth.theta())), DegToRad(1.5));
  // Window 1 + 0.5 t reaches 2.5 m after 3 s; 10 confirming scans follow.
  EXPECT_GE(accepted_at, 2.0);
  EXPECT_LT(accepted_at, 5.0);
  EXPECT_GE(r.searches(), 3);
}

TEST_F(RelocaliserTest, NeverAcceptsAScanFromSomewhereElse) {
  // Scans of a different room (a 5 x 5 m box) are not in this map.
  const Grid2D<uint8_t> other = mapping::testing::EmptyWorld(5.0, 5.0, 0.05);
  const RayCaster caster{Grid2D<uint8_t>(other)};
  const std::vector<Eigen::Vector2f> points =
      slam_.ScanPoints(PerfectScan(caster, Pose2(2.5, 2.5, 0.0), 0.0));
  Relocaliser r(RelocaliserOptions{}, mapping::ScanMatcherOptions{});
  r.Start(Pose2(3.0, 3.0, 0.0), TimeFromSeconds(0.0));
  for (int k = 0; k < 200; ++k) {
    EXPECT_FALSE(r.OnScan(TimeFromSeconds(0.025 * k), points, slam_.grid(), slam_.distance_map(),
                          std::nullopt)
                     .accepted);
  }
  EXPECT_TRUE(r.active());
}

TEST(RelocaliserOptionsTest, ValidationNamesTheBadOption) {
  RelocaliserOptions o;
  EXPECT_TRUE(ValidateRelocaliserOptions(o).ok());
  o.max_window = 0.5;
  EXPECT_NE(ValidateRelocaliserOptions(o).message().find("max_window"), std::string::npos);
  o = {};
  o.attempt_period = 0.0;
  EXPECT_NE(ValidateRelocaliserOptions(o).message().find("attempt_period"), std::string::npos);
}

}  // namespace
}  // namespace cartomatic::node
