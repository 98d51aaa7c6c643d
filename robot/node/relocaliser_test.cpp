#include "robot/node/relocaliser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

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

// Two 5 x 5 m rooms side by side behind a closed wall; `furnished_b`: the
// second is a copy of the first (box, pillar, wall stub), else bare.
Grid2D<uint8_t> TwoRooms(bool furnished_b) {
  Grid2D<uint8_t> g = mapping::testing::EmptyWorld(10.0, 5.0, 0.05);
  mapping::testing::AddBox(g, 4.95, 0.0, 5.05, 5.0);
  for (const double x : furnished_b ? std::vector<double>{0.0, 5.0} : std::vector<double>{0.0}) {
    mapping::testing::AddBox(g, x + 1.0, 1.0, x + 1.6, 1.3);
    mapping::testing::AddBox(g, x + 3.2, 3.4, x + 3.6, 3.8);
    mapping::testing::AddBox(g, x + 2.9, 0.0, x + 3.1, 1.5);
  }
  return g;
}

// Relocalises a robot at `truth` in room A, lost from `last_good`, in the
// own map of both rooms; the last searched step and whether one was accepted.
struct TwoRoomsRun {
  bool accepted = false;
  Pose2 pose;
  RelocalisationStep last_search;
  int ambiguous = 0;
  int searches = 0;
};

TwoRoomsRun RelocaliseInTwoRooms(bool furnished_b) {
  const RayCaster caster{TwoRooms(furnished_b)};
  // The own map from perfect scans at their poses (matching them one by one
  // would snap room B's into room A, the very ambiguity tested here).
  slam::SlamOMatic slam(slam::SlamOptions{}, Pose2(2.0, 2.5, 0.0));
  std::vector<LaserScan> scans;
  std::vector<slam::SlamOMatic::MapScan> at;
  for (const double x : {0.0, 5.0}) {
    for (const Pose2& p : {Pose2(x + 2.0, 2.5, 0.0), Pose2(x + 2.2, 2.3, 2.0),
                           Pose2(x + 2.4, 2.6, -2.0), Pose2(x + 2.0, 2.5, 3.1)}) {
      scans.push_back(PerfectScan(caster, p, 0.0));
      at.push_back({p, nullptr});
    }
  }
  for (size_t i = 0; i < scans.size(); ++i) at[i].scan = &scans[i];
  slam.RebuildMap(at, Pose2());
  const Pose2 truth(2.3, 2.2, 0.4);
  const std::vector<Eigen::Vector2f> points = slam.ScanPoints(PerfectScan(caster, truth, 0.0));
  Relocaliser r(RelocaliserOptions{}, mapping::ScanMatcherOptions{});
  r.Start(Pose2(2.0, 2.5, 0.0), TimeFromSeconds(0.0));
  TwoRoomsRun run;
  for (int k = 0; k < 400 && !run.accepted; ++k) {  // 10 s at 40 Hz, standing still.
    const RelocalisationStep s = r.OnScan(TimeFromSeconds(0.025 * k), points, slam.grid(),
                                          slam.distance_map(), std::nullopt);
    if (s.searched) run.last_search = s;
    if (s.accepted) {
      run.accepted = true;
      run.pose = s.pose;
    }
  }
  run.ambiguous = r.ambiguous_searches();
  run.searches = r.searches();
  std::printf("%s: %d searches, %d ambiguous, last best %.3f runner-up %.3f, accepted %d %s\n",
              furnished_b ? "look-alike rooms" : "one furnished room", run.searches, run.ambiguous,
              run.last_search.search_score, run.last_search.runner_up_score, run.accepted,
              run.pose.DebugString().c_str());
  return run;
}

TEST(RelocaliserAmbiguityTest, LookAlikeRoomsAreNeverAccepted) {
  // The scan fits room B exactly as well as room A: never accepted, every
  // search that found a pose reports the runner-up.
  const TwoRoomsRun run = RelocaliseInTwoRooms(/*furnished_b=*/true);
  EXPECT_FALSE(run.accepted);
  EXPECT_GE(run.searches, 5);
  EXPECT_EQ(run.ambiguous, run.searches);
  EXPECT_TRUE(run.last_search.ambiguous);
  EXPECT_GE(run.last_search.runner_up_score,
            run.last_search.search_score - RelocaliserOptions{}.ambiguity_margin);
}

TEST(RelocaliserAmbiguityTest, OneFurnishedRoomIsFoundUnambiguously) {
  // The same layout with room B bare: room A is the only fit.
  const TwoRoomsRun run = RelocaliseInTwoRooms(/*furnished_b=*/false);
  ASSERT_TRUE(run.accepted);
  EXPECT_LT((run.pose.translation() - Eigen::Vector2d(2.3, 2.2)).norm(), 0.05);
  EXPECT_LT(std::abs(NormalizeAngle(run.pose.theta() - 0.4)), DegToRad(1.5));
  EXPECT_EQ(run.ambiguous, 0);
}

TEST(RelocaliserOptionsTest, ValidationNamesTheBadOption) {
  RelocaliserOptions o;
  EXPECT_TRUE(ValidateRelocaliserOptions(o).ok());
  o.max_window = 0.5;
  EXPECT_NE(ValidateRelocaliserOptions(o).message().find("max_window"), std::string::npos);
  o = {};
  o.attempt_period = 0.0;
  EXPECT_NE(ValidateRelocaliserOptions(o).message().find("attempt_period"), std::string::npos);
  o = {};
  o.ambiguity_margin = -0.1;
  EXPECT_NE(ValidateRelocaliserOptions(o).message().find("ambiguity_margin"), std::string::npos);
  o = {};
  o.distinct_angular = 0.0;
  EXPECT_NE(ValidateRelocaliserOptions(o).message().find("distinct_angular"), std::string::npos);
}

}  // namespace
}  // namespace cartomatic::node
