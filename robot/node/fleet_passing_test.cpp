// Issue 17 §4: robots that meet on the way. In-process (the simulator's
// bodies and sensors, every node's real code, states exchanged at 5 Hz as on
// DDS), deterministic, outcomes asserted in simulated time.
#include <gmock/gmock.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "robot/node/robot_node.h"
#include "robot/node/testing/in_process_fleet.h"
#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using ::cartomatic::node::testing::InProcessFleet;
using ::cartomatic::testing::IsOk;

// A straight corridor `width` m wide inside, 16 m long, closed at both ends.
Grid2D<uint8_t> Corridor(double width) {
  const double res = 0.05;
  const int w = static_cast<int>(17.0 / res);
  const int h = static_cast<int>((width + 1.0) / res);
  Grid2D<uint8_t> plan(MapLimits(res, Eigen::Vector2d(-0.5, -0.5), w, h), 100);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const Eigen::Vector2d p = plan.limits().CellCenter(CellIndex(i, j));
      if (p.x() > 0.0 && p.x() < 16.0 && p.y() > 0.0 && p.y() < width) plan.at(i, j) = 0;
    }
  }
  return plan;
}

void Trace(InProcessFleet& fleet, int k) {
  if (std::getenv("CARTOMATIC_TRACE") == nullptr || k % 40 != 0) return;
  for (int r = 0; r < fleet.size(); ++r) {
    const RobotStatus s = fleet.node(r).status();
    const Eigen::Vector2d truth = fleet.sim().TruePose(r).translation();
    std::printf(
        "t=%.1f r%d %s true (%.2f %.2f) %s: %s\n", k * 0.05, r,
        std::string(RobotModeName(s.mode)).c_str(), truth.x(), truth.y(),
        std::string(control::FollowerStateName(fleet.node(r).diagnostics().follower)).c_str(),
        s.detail.c_str());
  }
}

// Two robots sent to each other's end of a corridor meet head-on halfway. A
// driving peer is free space in a plan, so each planned through the other
// and the safety stops held both (scale11, the hospital floor at 553 s): a
// peer that stands still is an obstacle, and they pass.
TEST(FleetPassingTest, TwoRobotsMeetingHeadOnInACorridorPass) {
  const double width = 2.0;
  InProcessFleet fleet(Corridor(width), {Pose2(1.0, 1.0, 0.0), Pose2(15.0, 1.0, M_PI)},
                       RobotNodeOptions());
  fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
  for (int k = 0; k < 10; ++k) fleet.Step();  // The first scans map the corridor.
  const Eigen::Vector2d goals[2] = {{14.5, 1.0}, {1.5, 1.0}};
  for (int r = 0; r < 2; ++r) {
    ASSERT_THAT(fleet.node(r).OnGoal(goals[r], fleet.sim().now()), IsOk());
  }
  bool reached[2] = {false, false};
  int k = 0;
  const int budget = 20 * 90;  // 90 simulated s: 13 m each at 0.3 m/s is ~45 s.
  for (; k < budget && !(reached[0] && reached[1]); ++k) {
    fleet.Step();
    Trace(fleet, k);
    for (int r = 0; r < 2; ++r) {
      if ((fleet.sim().TruePose(r).translation() - goals[r]).norm() < 0.5) reached[r] = true;
    }
  }
  for (int r = 0; r < 2; ++r) {
    EXPECT_TRUE(reached[r]) << "robot " << r << " at "
                            << fleet.sim().TruePose(r).translation().transpose() << ": "
                            << fleet.node(r).status().detail;
    EXPECT_EQ(fleet.node(r).diagnostics().losses, 0) << "robot " << r;
  }
  std::printf("head-on: both through after %.1f simulated s\n", k * 0.05);
}

}  // namespace
}  // namespace cartomatic::node
