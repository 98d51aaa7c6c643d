// A kidnapped robot (the simulator's kidnap fault, docs/simulator.md) notices
// it is lost, stops mapping, relocalises in its own map and goes on exploring
// with its pose right (docs/node.md, "Knowing when it is lost"). The
// simulator's ground truth is used only here, to judge.
#include <gmock/gmock.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "robot/node/robot_node.h"
#include "robot/node/testing/in_process_fleet.h"
#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using ::cartomatic::node::testing::InProcessFleet;
using ::cartomatic::node::testing::SmallBuilding;
using ::cartomatic::testing::IsOk;

double Error(InProcessFleet& fleet) {
  return (fleet.node(0).pose().translation() - fleet.sim().TruePose(0).translation()).norm();
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(KidnapTest, TheNodeNoticesStopsMappingRelocalisesAndGoesOn) {
  InProcessFleet fleet(SmallBuilding(), 1, RobotNodeOptions());
  const Pose2 start = fleet.sim().TruePose(0);
  fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
  // Explore until the robot is well away from its start (at most 60 s).
  std::vector<double> near, score;
  int k = 0;
  for (; k < 20 * 60; ++k) {
    fleet.Step();
    const LocalisationEvidence& e = fleet.node(0).last_localisation_evidence();
    if (e.known_points >= 60) near.push_back(e.near_fraction);
    score.push_back(e.match_score);
    if (k > 20 * 15 && (fleet.sim().TruePose(0).translation() - start.translation()).norm() > 2.0) {
      break;
    }
  }
  ASSERT_GT((fleet.sim().TruePose(0).translation() - start.translation()).norm(), 2.0);
  EXPECT_EQ(fleet.node(0).localisation().losses(), 0) << "no loss before the kidnap";
  std::printf(
      "before the kidnap (%.1f s): near fraction p1 %.2f p5 %.2f min %.2f, score p99 %.3f\n",
      k * 0.05, Quantile(near, 0.01), Quantile(near, 0.05), Quantile(near, 0.0),
      Quantile(score, 0.99));

  // Kidnap: back to the start area, turned by 100°.
  const Pose2 to(start.x(), start.y(), start.theta() + DegToRad(100.0));
  const Time kidnap_at = fleet.sim().now() + std::chrono::milliseconds(100);
  ASSERT_THAT(fleet.sim().ScheduleKidnap(0, kidnap_at, to), IsOk());
  const double offset = (fleet.node(0).pose().translation() - to.translation()).norm();

  std::optional<double> lost_at, relocalised_at;
  int keyframes_when_lost = 0, keyframes_at_relocalisation = 0;
  double error_at_relocalisation = 0.0;
  for (int i = 0; i < 20 * 60 && !relocalised_at; ++i) {
    fleet.Step();
    const double t = ToSeconds(fleet.sim().now() - kidnap_at);
    if (std::getenv("CARTOMATIC_TRACE") && i < 60) {
      const LocalisationEvidence& e = fleet.node(0).last_localisation_evidence();
      std::printf(
          "t=%.2f kidnaps %d err %.2f near %.2f of %d/%d score %.3f slope %.3f off %.3f %s %s\n", t,
          fleet.sim().kidnaps_done(), Error(fleet), e.near_fraction, e.known_points, e.points,
          e.match_score, e.translation_slope, e.odometry_offset ? e.odometry_offset->norm() : -1.0,
          std::string(LocalisationStateName(fleet.node(0).localisation().state())).c_str(),
          fleet.node(0).localisation().assessment().reason.c_str());
    }
    if (!lost_at && fleet.node(0).localisation().lost()) {
      lost_at = t;
      keyframes_when_lost = fleet.node(0).slam().keyframes();
      EXPECT_EQ(fleet.node(0).status().localisation, LocalisationState::kLost);
    }
    if (lost_at && fleet.node(0).diagnostics().relocalisations > 0) {
      relocalised_at = t;
      keyframes_at_relocalisation = fleet.node(0).slam().keyframes();
      error_at_relocalisation = Error(fleet);
    }
  }
  ASSERT_TRUE(lost_at.has_value()) << "the kidnap went unnoticed";
  EXPECT_LT(*lost_at, 1.0) << "noticed within a second";
  ASSERT_TRUE(relocalised_at.has_value()) << fleet.node(0).status().detail;
  EXPECT_EQ(keyframes_at_relocalisation, keyframes_when_lost) << "no insertions while lost";
  EXPECT_LT(error_at_relocalisation, 0.10);
  std::printf(
      "kidnap %.1f m: lost after %.2f s, relocalised after %.2f s (%d searches), error %.3f m\n",
      offset, *lost_at, *relocalised_at, fleet.node(0).diagnostics().relocalisation_searches,
      error_at_relocalisation);

  // It goes on exploring, with its pose right.
  double worst = 0.0;
  for (int i = 0; i < 20 * 30 && !fleet.AllFinal(); ++i) {
    fleet.Step();
    worst = std::max(worst, Error(fleet));
  }
  std::printf("30 s after: worst error %.3f m, %s, %d losses\n", worst,
              std::string(LocalisationStateName(fleet.node(0).status().localisation)).c_str(),
              fleet.node(0).localisation().losses());
  EXPECT_LT(worst, 0.15);
  EXPECT_EQ(fleet.node(0).status().localisation, LocalisationState::kOk);
  EXPECT_GT(fleet.sim().DistanceTravelled(0), 3.0);
}

TEST(KidnapTest, ARobotLostForLongerThanTheLimitFails) {
  // A relocaliser that can never find a pose (no search score reaches 1):
  // after max_time_lost the mission fails with a detail that says why.
  RobotNodeOptions options;
  options.relocalisation.min_search_score = 1.0;
  options.relocalisation.max_time_lost = 4.0;
  InProcessFleet fleet(SmallBuilding(), 1, options);
  const Pose2 start = fleet.sim().TruePose(0);
  fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
  for (int k = 0; k < 20 * 8; ++k) fleet.Step();  // 8 s of exploring.
  ASSERT_EQ(fleet.node(0).mode(), RobotMode::kExploring);
  const Time kidnap_at = fleet.sim().now() + std::chrono::milliseconds(100);
  ASSERT_THAT(fleet.sim().ScheduleKidnap(
                  0, kidnap_at, Pose2(start.x(), start.y(), start.theta() + DegToRad(120.0))),
              IsOk());
  std::optional<double> lost_at, failed_at;
  for (int i = 0; i < 20 * 15 && !failed_at; ++i) {
    fleet.Step();
    const double t = ToSeconds(fleet.sim().now() - kidnap_at);
    if (!lost_at && fleet.node(0).localisation().lost()) lost_at = t;
    if (fleet.node(0).mode() == RobotMode::kFailed) failed_at = t;
    if (lost_at && !failed_at) {
      EXPECT_EQ(fleet.node(0).mode(), RobotMode::kExploring) << "before the limit, at " << t;
    }
  }
  ASSERT_TRUE(lost_at.has_value()) << "the kidnap went unnoticed";
  ASSERT_TRUE(failed_at.has_value()) << fleet.node(0).status().detail;
  std::printf("lost after %.2f s, failed after %.2f s: %s\n", *lost_at, *failed_at,
              fleet.node(0).status().detail.c_str());
  EXPECT_GT(*failed_at - *lost_at, 4.0 - 0.1);
  EXPECT_LT(*failed_at - *lost_at, 4.0 + 0.5);
  EXPECT_THAT(fleet.node(0).status().detail, ::testing::HasSubstr("lost for 4 s"));
  EXPECT_EQ(fleet.node(0).status().localisation, LocalisationState::kLost);
  EXPECT_EQ(fleet.node(0).diagnostics().relocalisations, 0);
}

}  // namespace
}  // namespace cartomatic::node
