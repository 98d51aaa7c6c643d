#include "robot/node/robot_node.h"

#include <gmock/gmock.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <variant>

#include "robot/node/testing/in_process_fleet.h"
#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using ::cartomatic::testing::IsOk;

using ::cartomatic::node::testing::InProcessFleet;
using ::cartomatic::node::testing::SmallBuilding;

TEST(RobotNodeOptionsTest, RejectsBadValues) {
  RobotNodeOptions o;
  EXPECT_THAT(ValidateRobotNodeOptions(o), IsOk());
  o.strategy = "random";
  EXPECT_FALSE(ValidateRobotNodeOptions(o).ok());
  o = RobotNodeOptions();
  o.mission.replan_period = 0.0;
  EXPECT_FALSE(ValidateRobotNodeOptions(o).ok());
}

TEST(RobotNodeTest, KeepsTheLatestRgbdFrameAndABoundedQueue) {
  RobotNode node(0, Pose2(1.0, 1.0, 0.0), RobotNodeOptions{});
  EXPECT_FALSE(node.latest_rgbd_frame().has_value());
  const int n = static_cast<int>(RobotNode::kRgbdQueueCapacity) + 2;
  for (int k = 0; k < n; ++k) {
    RgbdFrame f;
    f.stamp = TimeFromSeconds(k);
    f.intrinsics = CameraIntrinsics::FromFieldOfView(8, 6, 1.0, 0.75);
    f.depth_mm.assign(48, static_cast<uint16_t>(1000 + k));
    node.OnRgbdFrame(f);
  }
  ASSERT_TRUE(node.latest_rgbd_frame().has_value());
  EXPECT_EQ(node.latest_rgbd_frame()->depth_mm.front(), 1000 + n - 1);
  EXPECT_EQ(node.rgbd_frames_received(), n);
  EXPECT_EQ(node.rgbd_frames_dropped(), 2);
  const std::vector<RgbdFrame> queued = node.TakeRgbdFrames();
  ASSERT_EQ(queued.size(), RobotNode::kRgbdQueueCapacity);
  EXPECT_EQ(queued.front().stamp, TimeFromSeconds(2));  // The two oldest were dropped.
  EXPECT_EQ(queued.back().stamp, TimeFromSeconds(n - 1));
  EXPECT_TRUE(node.TakeRgbdFrames().empty());
  EXPECT_TRUE(node.latest_rgbd_frame().has_value());  // Draining keeps the latest.
}

TEST(RobotNodeTest, IdleUntilStartedAndStopsOnAbort) {
  InProcessFleet fleet(SmallBuilding(), 1, RobotNodeOptions());
  for (int k = 0; k < 20; ++k) fleet.Step();
  EXPECT_EQ(fleet.node(0).mode(), RobotMode::kIdle);
  EXPECT_LT(fleet.sim().DistanceTravelled(0), 1e-6);
  fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
  for (int k = 0; k < 200 && fleet.sim().DistanceTravelled(0) < 1.0; ++k) fleet.Step();
  EXPECT_EQ(fleet.node(0).mode(), RobotMode::kExploring);
  ASSERT_GT(fleet.sim().DistanceTravelled(0), 1.0) << fleet.node(0).status().detail;
  fleet.Command(MissionCommand::Of(MissionCommandKind::kAbort));
  EXPECT_EQ(fleet.node(0).mode(), RobotMode::kAborted);
  for (int k = 0; k < 20; ++k) fleet.Step();  // 1 s of simulated time.
  const sim::TrackSpeeds speeds = fleet.sim().ActualTrackSpeeds(0);
  EXPECT_NEAR(speeds.left, 0.0, 1e-3);
  EXPECT_NEAR(speeds.right, 0.0, 1e-3);
  // A second start is refused only while running.
  EXPECT_THAT(
      fleet.node(0).OnCommand(MissionCommand::Of(MissionCommandKind::kStart), fleet.sim().now()),
      IsOk());
}

// The end of a mission without a race (docs/node.md "Keeping the keyframes"):
// in a final mode the robot records no keyframe, so what it has recorded
// when it gets there is its final count. Standing still it would otherwise
// record one every keyframe_interval (5 s), as it does while idle.
TEST(RobotNodeTest, RecordsNoKeyframeInAFinalMode) {
  InProcessFleet fleet(SmallBuilding(), 1, RobotNodeOptions());
  RobotNode& node = fleet.node(0);
  const int first = node.slam().keyframes();
  for (int k = 0; k < 20 * 12; ++k) fleet.Step();  // 12 s idle, standing still.
  EXPECT_TRUE(node.recording_keyframes());
  EXPECT_GE(node.slam().keyframes(), first + 2);
  fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
  for (int k = 0; k < 20 * 5; ++k) fleet.Step();
  EXPECT_FALSE(node.TakeKeyframes().empty());
  fleet.Command(MissionCommand::Of(MissionCommandKind::kAbort));
  ASSERT_EQ(node.mode(), RobotMode::kAborted);
  EXPECT_FALSE(node.recording_keyframes());
  const int at_the_end = node.slam().keyframes();
  for (int k = 0; k < 20 * 12; ++k) fleet.Step();  // Braking, then 12 s still.
  EXPECT_EQ(node.slam().keyframes(), at_the_end);
  EXPECT_TRUE(node.TakeKeyframes().empty());
  // A new mission records again.
  fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
  EXPECT_TRUE(node.recording_keyframes());
}

TEST(RobotNodeTest, ReturnsHomeBeforeTheTimeLimit) {
  InProcessFleet fleet(SmallBuilding(), 1, RobotNodeOptions());
  MissionCommand start = MissionCommand::Of(MissionCommandKind::kStart);
  start.time_limit = std::chrono::seconds(50);  // With a 30 s margin: ~20 s of exploring.
  fleet.Command(start);
  for (int k = 0; k < 20 * 60 && !fleet.AllFinal(); ++k) fleet.Step();
  EXPECT_EQ(fleet.node(0).mode(), RobotMode::kDone) << fleet.node(0).status().detail;
  EXPECT_LT(
      (fleet.sim().TruePose(0).translation() - fleet.node(0).status().pose.translation()).norm(),
      0.1);
}

// A simulator restart mid-drive (its clock back to t = 0) or a repeated
// instant: the node goes on with its map and mission; it used to abort in the
// follower (dt = 0 after the time base moved).
TEST(RobotNodeTest, AClockThatGoesBackMidDriveIsNoCrash) {
  InProcessFleet fleet(SmallBuilding(), 1, RobotNodeOptions());
  fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
  for (int k = 0; k < 20 * 30; ++k) fleet.Step();  // Past the calibration spin, driving.
  RobotNode& node = fleet.node(0);
  ASSERT_EQ(node.mode(), RobotMode::kExploring) << node.status().detail;
  const Time last = node.status().stamp;
  node.Tick(last);  // The same instant again.
  const control::TrackCommand after = node.Tick(Time() + std::chrono::milliseconds(50));
  EXPECT_TRUE(std::isfinite(after.left) && std::isfinite(after.right));
  node.Tick(Time() + std::chrono::milliseconds(100));
  EXPECT_EQ(node.mode(), RobotMode::kExploring) << node.status().detail;
}

TEST(RobotNodeTest, ThreeRobotsExploreASmallBuilding) {
  InProcessFleet fleet(SmallBuilding(), 3, RobotNodeOptions());
  fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
  const int max_steps = 20 * 400;  // 400 simulated seconds.
  int k = 0;
  const bool trace = std::getenv("CARTOMATIC_TRACE") != nullptr;  // Every 2 s, for debugging.
  for (; k < max_steps && !fleet.AllFinal(); ++k) {
    fleet.Step();
    if (trace && k % 40 == 0) {
      for (int r = 0; r < fleet.size(); ++r) {
        const RobotStatus s = fleet.node(r).status();
        const Eigen::Vector2d truth = fleet.sim().TruePose(r).translation();
        const Eigen::Vector2d target = s.target.value_or(Eigen::Vector2d::Zero());
        std::printf(
            "t=%.1f r%d %s at (%.2f %.2f) true (%.2f %.2f) goal (%.2f %.2f) %s: %s\n", k * 0.05, r,
            std::string(RobotModeName(s.mode)).c_str(), s.pose.translation().x(),
            s.pose.translation().y(), truth.x(), truth.y(), target.x(), target.y(),
            std::string(control::FollowerStateName(fleet.node(r).diagnostics().follower)).c_str(),
            s.detail.c_str());
      }
    }
  }
  const double coverage = fleet.Coverage();
  std::printf("3 robots: %.1f s simulated, coverage %.3f\n", k * 0.05, coverage);
  for (int r = 0; r < fleet.size(); ++r) {
    const RobotStatus s = fleet.node(r).status();
    std::printf("  robot %d: %s (%s), %.1f m, goals %d reached %d failed, SLAM RMSE %.3f m\n", r,
                std::string(RobotModeName(s.mode)).c_str(), s.detail.c_str(), s.distance,
                fleet.node(r).diagnostics().goals_reached, fleet.node(r).diagnostics().goals_failed,
                fleet.error(r).Rmse());
    const NodeDiagnostics d = fleet.node(r).diagnostics();
    std::printf(
        "  robot %d: localisation %s quality %.2f, %d losses, %.1f s lost, %d scans unmapped\n", r,
        std::string(LocalisationStateName(s.localisation)).c_str(), s.localisation_quality,
        d.losses, d.time_lost, d.scans_not_inserted);
    // No false alarm in an ordinary exploration.
    EXPECT_EQ(d.losses, 0) << "robot " << r;
    EXPECT_NE(s.localisation, LocalisationState::kLost);
    EXPECT_EQ(s.mode, RobotMode::kDone) << s.detail;
    // Every robot keeps track (the corridor runaway of issue 3's open bug gave 1-9 m).
    EXPECT_LT(fleet.error(r).Rmse(), 0.15) << "robot " << r;
  }
  EXPECT_GT(coverage, 0.95);
}

}  // namespace
}  // namespace cartomatic::node
