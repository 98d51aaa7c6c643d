#include "gcs_server/fleet/mission_tracker.h"

#include <gtest/gtest.h>

namespace cartomatic::gcs {
namespace {

RobotStatus State(int id, const std::string& mode, double t) {
  RobotStatus s;
  s.robot = id;
  s.mode = RobotModeFromName(mode).value();
  s.stamp = TimeFromSeconds(t);
  return s;
}

Time T(double s) { return TimeFromSeconds(s); }

TEST(MissionTrackerTest, EndsWhenEveryRobotTakingPartIsFinalAfterTheStart) {
  FleetRegistry fleet;
  for (int id : {0, 1, 2}) fleet.OnState(State(id, "done", 5.0), TimeFromSeconds(0));
  MissionPlan plan{{0, 1}, std::chrono::seconds(600), T(10.0)};
  // "done" from before the start is the previous mission's.
  EXPECT_FALSE(MissionEndReason(plan, fleet, T(11.0)));
  fleet.OnState(State(0, "exploring", 11.0), TimeFromSeconds(1));
  fleet.OnState(State(1, "exploring", 11.0), TimeFromSeconds(1));
  EXPECT_FALSE(MissionEndReason(plan, fleet, T(12.0)));
  fleet.OnState(State(0, "done", 300.0), TimeFromSeconds(2));
  EXPECT_FALSE(MissionEndReason(plan, fleet, T(300.0)));
  fleet.OnState(State(1, "stuck", 310.0), TimeFromSeconds(3));
  EXPECT_EQ(MissionEndReason(plan, fleet, T(310.0)),
            MissionEnd::kAllFinished);  // Robot 2 is not in it.
}

TEST(MissionTrackerTest, LostRobotsCountAsFinishedAndTheTimeLimitEndsIt) {
  FleetRegistry fleet;
  fleet.OnState(State(0, "exploring", 1.0), TimeFromSeconds(0));
  fleet.OnState(State(1, "exploring", 1.0), TimeFromSeconds(0));
  MissionPlan plan{{0, 1}, std::chrono::seconds(100), T(0.5)};
  fleet.OnLost(1, "killed");
  EXPECT_FALSE(MissionEndReason(plan, fleet, T(50.0)));
  EXPECT_EQ(MissionEndReason(plan, fleet, T(100.5)), MissionEnd::kTimeLimit);
  fleet.OnState(State(0, "done", 60.0), TimeFromSeconds(1));
  EXPECT_EQ(MissionEndReason(plan, fleet, T(60.0)), MissionEnd::kAllFinished);
}

TEST(MissionTrackerTest, ChoosesTheFirstLiveRobots) {
  FleetRegistry fleet;
  for (int id : {4, 1, 3}) fleet.OnState(State(id, "idle", 0.0), TimeFromSeconds(0));
  EXPECT_EQ(ChooseMissionRobots(fleet, std::nullopt), (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(ChooseMissionRobots(fleet, 2), (std::vector<int>{1, 3}));
  EXPECT_TRUE(ChooseMissionRobots(fleet, 4).empty());
}

}  // namespace
}  // namespace cartomatic::gcs
