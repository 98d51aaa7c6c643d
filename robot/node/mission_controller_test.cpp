#include "robot/node/mission_controller.h"

#include <gmock/gmock.h>

#include <chrono>
#include <cmath>

#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::Optional;

constexpr int kRobot = 1;
const Pose2 kHome(1.0, 2.0, 0.0);

Time At(double seconds) { return TimeFromSeconds(seconds); }

MissionCommand Start(std::optional<Duration> time_limit = std::nullopt) {
  MissionCommand c = MissionCommand::Of(MissionCommandKind::kStart);
  c.time_limit = time_limit;
  return c;
}

// A controller exploring since 10 s (default options unless given).
MissionController Exploring(const MissionControllerOptions& options = {}) {
  MissionController mission(kRobot, kHome, options);
  EXPECT_THAT(mission.OnCommand(Start(), At(10.0)), IsOk());
  return mission;
}

TEST(MissionControllerTest, StartsIdleAndStartExplores) {
  MissionController mission(kRobot, kHome, {});
  EXPECT_EQ(mission.mode(), RobotMode::kIdle);
  EXPECT_FALSE(mission.on_mission());
  EXPECT_THAT(mission.OnCommand(Start(), At(10.0)), IsOk());
  EXPECT_EQ(mission.mode(), RobotMode::kExploring);
  EXPECT_TRUE(mission.on_mission());
  EXPECT_EQ(mission.detail(), "mission started");
  EXPECT_FALSE(mission.goal());
  EXPECT_TRUE(mission.SelectionDue(At(10.0)));  // No goal yet: run the allocator.
}

TEST(MissionControllerTest, RefusesASecondStartAndABadTimeLimit) {
  MissionController idle(kRobot, kHome, {});
  EXPECT_THAT(idle.OnCommand(Start(std::chrono::seconds(0)), At(1.0)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("time limit")));
  EXPECT_EQ(idle.mode(), RobotMode::kIdle);

  MissionController mission = Exploring();
  EXPECT_THAT(mission.OnCommand(Start(), At(11.0)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("already on a mission")));
  mission.GoHome(At(12.0), "test");
  EXPECT_THAT(mission.OnCommand(Start(), At(13.0)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("already on a mission")));
  // Once the mission is over, a new one may start.
  ASSERT_THAT(mission.OnCommand(MissionCommand::Of(MissionCommandKind::kAbort), At(14.0)), IsOk());
  EXPECT_THAT(mission.OnCommand(Start(), At(15.0)), IsOk());
  EXPECT_EQ(mission.mode(), RobotMode::kExploring);
}

TEST(MissionControllerTest, IgnoresCommandsForOtherRobots) {
  MissionController mission(kRobot, kHome, {});
  EXPECT_THAT(mission.OnCommand(MissionCommand::Of(MissionCommandKind::kStart, 2), At(1.0)),
              IsOk());
  EXPECT_EQ(mission.mode(), RobotMode::kIdle);
  EXPECT_THAT(mission.OnCommand(MissionCommand::Of(MissionCommandKind::kStart, kRobot), At(1.0)),
              IsOk());
  EXPECT_EQ(mission.mode(), RobotMode::kExploring);
}

TEST(MissionControllerTest, AbortStopsTheRobotFromAnyMode) {
  for (MissionCommandKind kind : {MissionCommandKind::kAbort, MissionCommandKind::kStopRobot}) {
    const MissionCommand abort = MissionCommand::Of(kind, kRobot);
    MissionController idle(kRobot, kHome, {});
    EXPECT_THAT(idle.OnCommand(abort, At(1.0)), IsOk());
    EXPECT_EQ(idle.mode(), RobotMode::kAborted);

    MissionController exploring = Exploring();
    ASSERT_TRUE(exploring.OnFrontier(At(11.0), Eigen::Vector2d(5.0, 2.0), 0, 3));
    EXPECT_THAT(exploring.OnCommand(abort, At(12.0)), IsOk());
    EXPECT_EQ(exploring.mode(), RobotMode::kAborted);
    EXPECT_EQ(exploring.detail(), "aborted by command");
    EXPECT_FALSE(exploring.goal());
    EXPECT_FALSE(exploring.on_mission());

    MissionController returning = Exploring();
    returning.GoHome(At(11.0), "test");
    EXPECT_THAT(returning.OnCommand(abort, At(12.0)), IsOk());
    EXPECT_EQ(returning.mode(), RobotMode::kAborted);

    MissionController done = Exploring();
    done.GoHome(At(11.0), "test");
    ASSERT_EQ(done.TrackGoal(At(12.0), kHome.translation()), GoalProgress::kHome);
    EXPECT_THAT(done.OnCommand(abort, At(13.0)), IsOk());
    EXPECT_EQ(done.mode(), RobotMode::kAborted);
  }
}

TEST(MissionControllerTest, ReturnHomeOnlyWhileExploring) {
  const MissionCommand home = MissionCommand::Of(MissionCommandKind::kReturnHome);
  MissionController idle(kRobot, kHome, {});
  EXPECT_THAT(idle.OnCommand(home, At(1.0)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("is idle, not exploring")));
  EXPECT_EQ(idle.mode(), RobotMode::kIdle);

  MissionController mission = Exploring();
  ASSERT_TRUE(mission.OnFrontier(At(11.0), Eigen::Vector2d(5.0, 2.0), 0, 3));
  EXPECT_THAT(mission.OnCommand(home, At(12.0)), IsOk());
  EXPECT_EQ(mission.mode(), RobotMode::kReturning);
  EXPECT_EQ(mission.detail(), "return commanded");
  ASSERT_TRUE(mission.goal());
  EXPECT_TRUE(mission.goal()->home);
  EXPECT_EQ(mission.goal()->point, kHome.translation());
  // Already returning.
  EXPECT_THAT(mission.OnCommand(home, At(13.0)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("is returning")));
}

TEST(MissionControllerTest, LeavesForHomeWhenTheTimeIsNearlyUp) {
  MissionControllerOptions options;
  options.return_speed = 0.25;
  options.return_margin = 30.0;
  MissionController mission(kRobot, kHome, options);
  ASSERT_THAT(mission.OnCommand(Start(std::chrono::seconds(100)), At(10.0)), IsOk());
  // 5 m from home: 1.5 x 5 m at 0.25 m/s = 30 s, plus a margin of a tenth of
  // the mission (10 s, less than return_margin): leave 60 s into the mission.
  const Eigen::Vector2d far = kHome.translation() + Eigen::Vector2d(3.0, 4.0);
  EXPECT_EQ(mission.ReasonToGoHome(At(69.0), far, 1.0), std::nullopt);
  EXPECT_THAT(mission.ReasonToGoHome(At(70.0), far, 1.0), Optional(std::string("time nearly up")));
  // At home it may explore until the margin.
  EXPECT_EQ(mission.ReasonToGoHome(At(99.0), kHome.translation(), 1.0), std::nullopt);
  // Without a time limit in the command: default_time_limit (30 min).
  MissionController long_mission = Exploring();
  // (30 s home, return_margin 30 s: leave 1740 s into the mission).
  EXPECT_EQ(long_mission.ReasonToGoHome(At(1749.0), far, 1.0), std::nullopt);
  EXPECT_TRUE(long_mission.ReasonToGoHome(At(1750.0), far, 1.0));
}

TEST(MissionControllerTest, LeavesForHomeOnALowBattery) {
  MissionController mission = Exploring();
  EXPECT_EQ(mission.ReasonToGoHome(At(11.0), kHome.translation(), 0.16), std::nullopt);
  EXPECT_THAT(mission.ReasonToGoHome(At(11.0), kHome.translation(), 0.14),
              Optional(std::string("battery low")));
}

TEST(MissionControllerTest, GoesHomeAfterNoFrontierForTheGracePeriod) {
  MissionControllerOptions options;
  options.no_frontier_grace = 4.0;
  MissionController mission = Exploring(options);
  EXPECT_EQ(mission.OnNoFrontier(At(20.0), "no frontier reachable"), std::nullopt);
  EXPECT_EQ(mission.detail(), "no frontier reachable");
  EXPECT_EQ(mission.frontiers_seen(), 0);
  EXPECT_EQ(mission.OnNoFrontier(At(23.9), "no frontier reachable"), std::nullopt);
  EXPECT_THAT(mission.OnNoFrontier(At(24.0), "no frontier reachable"),
              Optional(std::string("no frontier left")));
  // A frontier in between restarts the grace period.
  MissionController again = Exploring(options);
  EXPECT_EQ(again.OnNoFrontier(At(20.0), "none"), std::nullopt);
  EXPECT_TRUE(again.OnFrontier(At(22.0), Eigen::Vector2d(5.0, 2.0), 0, 1));
  EXPECT_EQ(again.OnNoFrontier(At(24.0), "none"), std::nullopt);
}

TEST(MissionControllerTest, GoesHomeWhenTheFleetsMapStopsGrowing) {
  MissionControllerOptions options;
  options.stale_timeout = 120.0;
  options.growth_area = 2.0;
  options.growth_fraction = 0.005;
  MissionController mission = Exploring(options);
  const double cell = 0.01;                                                   // m² (10 cm cells).
  EXPECT_EQ(mission.ObserveMappedArea(10000, cell, At(20.0)), std::nullopt);  // 100 m² known.
  // Growth below max(2 m², 0.5 % of 100 m²) = 2 m² does not count...
  EXPECT_EQ(mission.ObserveMappedArea(10150, cell, At(100.0)), std::nullopt);
  EXPECT_THAT(mission.ObserveMappedArea(10190, cell, At(140.0)),
              Optional(HasSubstr("no new area mapped for 120 s")));
  // ...2 m² does, and restarts the clock.
  MissionController growing = Exploring(options);
  EXPECT_EQ(growing.ObserveMappedArea(10000, cell, At(20.0)), std::nullopt);
  EXPECT_EQ(growing.ObserveMappedArea(10200, cell, At(100.0)), std::nullopt);
  EXPECT_EQ(growing.ObserveMappedArea(10200, cell, At(219.0)), std::nullopt);
  EXPECT_TRUE(growing.ObserveMappedArea(10200, cell, At(220.0)));
}

TEST(MissionControllerTest, FrontierGoalsAndReselection) {
  MissionControllerOptions options;
  options.reselect_period = 6.0;
  MissionController mission = Exploring(options);
  mission.MarkSelection(At(11.0));
  EXPECT_TRUE(mission.OnFrontier(At(11.0), Eigen::Vector2d(5.0, 2.0), 1, 4));
  ASSERT_TRUE(mission.goal());
  EXPECT_FALSE(mission.goal()->home);
  EXPECT_EQ(mission.frontiers_seen(), 4);
  EXPECT_THAT(mission.detail(), HasSubstr("frontier at (5.0"));
  EXPECT_THAT(mission.detail(), HasSubstr("rank 1"));
  EXPECT_FALSE(mission.SelectionDue(At(16.9)));
  EXPECT_TRUE(mission.SelectionDue(At(17.0)));
  // The same frontier again (within 0.3 m) is not a new goal.
  EXPECT_FALSE(mission.OnFrontier(At(17.0), Eigen::Vector2d(5.2, 2.0), 0, 4));
  EXPECT_TRUE(mission.OnFrontier(At(17.0), Eigen::Vector2d(7.0, 2.0), 0, 4));
}

TEST(MissionControllerTest, AReachedFrontierIsBlacklisted) {
  MissionController mission = Exploring();
  const Eigen::Vector2d frontier(5.0, 2.0);
  ASSERT_TRUE(mission.OnFrontier(At(11.0), frontier, 0, 1));
  mission.OnFrontierReached(At(20.0), frontier + Eigen::Vector2d(0.2, 0.0));
  EXPECT_EQ(mission.goals_reached(), 1);
  EXPECT_FALSE(mission.goal());
  EXPECT_TRUE(mission.blacklist().Contains(frontier, At(21.0)));
  EXPECT_EQ(mission.mode(), RobotMode::kExploring);
}

TEST(MissionControllerTest, GivesUpAGoalWithoutProgress) {
  MissionControllerOptions options;
  options.progress_timeout = 12.0;
  options.progress_distance = 0.25;
  MissionController mission = Exploring(options);
  const Eigen::Vector2d frontier(5.0, 2.0);
  ASSERT_TRUE(mission.OnFrontier(At(10.0), frontier, 0, 1));
  const Eigen::Vector2d there(3.0, 2.0);  // 2 m short of it.
  EXPECT_EQ(mission.TrackGoal(At(10.0), there), GoalProgress::kOnTheWay);
  // 0.3 m closer at 15 s is progress; 0.1 m more at 20 s is not.
  EXPECT_EQ(mission.TrackGoal(At(15.0), there + Eigen::Vector2d(0.3, 0.0)),
            GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.TrackGoal(At(20.0), there + Eigen::Vector2d(0.4, 0.0)),
            GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.TrackGoal(At(27.0), there + Eigen::Vector2d(0.4, 0.0)),
            GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.TrackGoal(At(27.1), there + Eigen::Vector2d(0.4, 0.0)),
            GoalProgress::kNoProgress);
  // Giving it up blacklists the frontier and waits replan_period for the next.
  EXPECT_EQ(mission.GiveUpGoal(At(27.1), "no progress towards the goal"),
            GiveUpOutcome::kRetryLater);
  EXPECT_EQ(mission.goals_failed(), 1);
  EXPECT_EQ(mission.detail(), "no progress towards the goal");
  EXPECT_TRUE(mission.blacklist().Contains(frontier, At(28.0)));
  EXPECT_TRUE(mission.Waiting(At(29.0)));
  EXPECT_FALSE(mission.Waiting(At(29.1)));
  EXPECT_EQ(mission.GiveUpGoal(At(30.0), "again"), GiveUpOutcome::kNoGoal);  // None left.
  EXPECT_EQ(mission.goals_failed(), 1);
}

// scale11, the whole hospital floor: the way home from the end of a wing's
// corridor first leads away from the start for longer than progress_timeout.
// Getting closer along the planned way is progress; a way that stops
// shrinking is not, and the straight line alone still counts as before.
TEST(MissionControllerTest, ProgressAlongThePlannedWayCountsWhenItLeadsAway) {
  MissionControllerOptions options;
  options.progress_timeout = 12.0;
  options.progress_distance = 0.25;
  MissionController mission = Exploring(options);
  mission.GoHome(At(10.0), "test");  // Home is (1, 2).
  Eigen::Vector2d at(1.0, 62.0);     // 60 m away in a straight line, 90 m along the way.
  mission.OnPathDistance(At(10.0), 90.0);
  EXPECT_EQ(mission.TrackGoal(At(10.0), at), GoalProgress::kOnTheWay);
  // 0.4 m/s down a corridor that leads away for 30 s, a plan every 2 s.
  for (double t = 12.0; t <= 40.0; t += 2.0) {
    at.y() += 0.8;
    mission.OnPathDistance(At(t), 90.0 - 0.4 * (t - 10.0));
    ASSERT_EQ(mission.TrackGoal(At(t), at), GoalProgress::kOnTheWay) << "t = " << t;
  }
  // Then stuck: the way stops shrinking (and a longer way after a detour
  // found in the map is no progress either).
  mission.OnPathDistance(At(45.0), 80.0);
  EXPECT_EQ(mission.TrackGoal(At(52.0), at), GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.TrackGoal(At(52.1), at), GoalProgress::kNoProgress);
  EXPECT_DOUBLE_EQ(mission.goal()->best_path, 78.0);

  // Nonsense is ignored; without a goal nothing happens.
  MissionController other = Exploring(options);
  other.OnPathDistance(At(11.0), 5.0);  // No goal: no-op.
  ASSERT_TRUE(other.OnFrontier(At(12.0), Eigen::Vector2d(5.0, 2.0), 0, 1));
  other.OnPathDistance(At(12.0), std::nan(""));
  other.OnPathDistance(At(13.0), -1.0);
  EXPECT_EQ(other.goal()->best_path, std::numeric_limits<double>::infinity());
  // The first distance of a goal sets the mark, it is no progress by itself.
  other.OnPathDistance(At(14.0), 30.0);
  EXPECT_EQ(other.goal()->best_path, 30.0);
  EXPECT_EQ(other.goal()->last_progress, At(12.0));
}

TEST(MissionControllerTest, ArrivesHomeWithinTheTolerance) {
  MissionControllerOptions options;
  options.home_tolerance = 0.35;
  MissionController mission = Exploring(options);
  mission.GoHome(At(50.0), "time nearly up");
  EXPECT_EQ(mission.mode(), RobotMode::kReturning);
  EXPECT_EQ(mission.detail(), "time nearly up");
  EXPECT_EQ(mission.TrackGoal(At(60.0), kHome.translation() + Eigen::Vector2d(0.4, 0.0)),
            GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.TrackGoal(At(61.0), kHome.translation() + Eigen::Vector2d(0.3, 0.0)),
            GoalProgress::kHome);
  EXPECT_EQ(mission.mode(), RobotMode::kDone);
  EXPECT_EQ(mission.detail(), "back at the start");
  EXPECT_FALSE(mission.goal());
  EXPECT_TRUE(IsFinal(mission.mode()));
}

TEST(MissionControllerTest, MaxFailuresOfFrontiersGoHomeAndOfTheWayHomeStick) {
  MissionControllerOptions options;
  options.max_failures = 3;
  options.replan_period = 2.0;
  MissionController mission = Exploring(options);
  double t = 20.0;
  for (int k = 0; k < 2; ++k, t += 5.0) {
    ASSERT_TRUE(mission.OnFrontier(At(t), Eigen::Vector2d(5.0 + 2.0 * k, 2.0), 0, 3));
    EXPECT_EQ(mission.GiveUpGoal(At(t), "planning failed"), GiveUpOutcome::kRetryLater);
    EXPECT_EQ(mission.mode(), RobotMode::kExploring);
  }
  // The third frontier in a row: what could be explored is; head home.
  ASSERT_TRUE(mission.OnFrontier(At(t), Eigen::Vector2d(12.0, 2.0), 0, 3));
  EXPECT_EQ(mission.GiveUpGoal(At(t), "planning failed"), GiveUpOutcome::kGoingHome);
  EXPECT_EQ(mission.mode(), RobotMode::kReturning);
  EXPECT_THAT(mission.detail(), HasSubstr("3 goals failed in a row, going home"));
  ASSERT_TRUE(mission.goal());
  EXPECT_TRUE(mission.goal()->home);
  // The way home fails three times in a row (the node re-issues GoHome after
  // each wait): stuck.
  for (int k = 0; k < 2; ++k) {
    t += 5.0;
    EXPECT_EQ(mission.GiveUpGoal(At(t), "planning failed"), GiveUpOutcome::kRetryLater);
    EXPECT_EQ(mission.mode(), RobotMode::kReturning);
    EXPECT_THAT(mission.detail(), HasSubstr("will retry the way home"));
    EXPECT_TRUE(mission.Waiting(At(t + 1.0)));
    mission.GoHome(At(t + 2.0), mission.detail());
  }
  EXPECT_EQ(mission.GiveUpGoal(At(t + 5.0), "planning failed"), GiveUpOutcome::kStuck);
  EXPECT_EQ(mission.mode(), RobotMode::kStuck);
  EXPECT_THAT(mission.detail(), HasSubstr("3 goals failed in a row"));
  EXPECT_FALSE(mission.on_mission());
  EXPECT_EQ(mission.goals_failed(), 6);
}

TEST(MissionControllerTest, AReachedGoalResetsTheFailureCount) {
  MissionControllerOptions options;
  options.max_failures = 2;
  MissionController mission = Exploring(options);
  ASSERT_TRUE(mission.OnFrontier(At(20.0), Eigen::Vector2d(5.0, 2.0), 0, 3));
  EXPECT_EQ(mission.GiveUpGoal(At(20.0), "planning failed"), GiveUpOutcome::kRetryLater);
  ASSERT_TRUE(mission.OnFrontier(At(25.0), Eigen::Vector2d(7.0, 2.0), 0, 3));
  mission.OnFrontierReached(At(30.0), Eigen::Vector2d(7.0, 2.0));
  ASSERT_TRUE(mission.OnFrontier(At(31.0), Eigen::Vector2d(9.0, 2.0), 0, 3));
  EXPECT_EQ(mission.GiveUpGoal(At(31.0), "planning failed"), GiveUpOutcome::kRetryLater);
  EXPECT_EQ(mission.mode(), RobotMode::kExploring);
}

TEST(MissionControllerTest, RebaseMovesTheDeadlinesToTheNewClock) {
  MissionControllerOptions options;
  options.progress_timeout = 12.0;
  MissionController mission(kRobot, kHome, options);
  ASSERT_THAT(mission.OnCommand(Start(std::chrono::seconds(100)), At(1000.0)), IsOk());
  ASSERT_TRUE(mission.OnFrontier(At(1010.0), Eigen::Vector2d(5.0, 2.0), 0, 1));
  mission.RebaseTime(-FromSeconds(1000.0));  // The clock restarted: 1010 s is now 10 s.
  EXPECT_EQ(mission.goal()->last_progress, At(10.0));
  EXPECT_EQ(mission.TrackGoal(At(22.0), Eigen::Vector2d(3.0, 2.0)), GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.TrackGoal(At(34.1), Eigen::Vector2d(3.0, 2.0)), GoalProgress::kNoProgress);
  // The mission started at 0 s on the new clock: 100 s limit, 10 s margin.
  EXPECT_EQ(mission.ReasonToGoHome(At(89.0), kHome.translation(), 1.0), std::nullopt);
  EXPECT_TRUE(mission.ReasonToGoHome(At(90.0), kHome.translation(), 1.0));
}

// Issue 19 leftovers (interop2): an operator goal (a ROS 2 goal pose) while exploring.
TEST(MissionControllerTest, OperatorGoalReplacesTheFrontierUntilReachedThenExploresAgain) {
  MissionController mission = Exploring();
  ASSERT_TRUE(mission.OnFrontier(At(11.0), Eigen::Vector2d(5.0, 5.0), 0, 3));
  ASSERT_THAT(mission.SetOperatorGoal(At(12.0), Eigen::Vector2d(3.0, -1.0)), IsOk());
  ASSERT_TRUE(mission.goal());
  EXPECT_TRUE(mission.goal()->operator_goal);
  EXPECT_DOUBLE_EQ(mission.goal()->point.x(), 3.0);
  EXPECT_DOUBLE_EQ(mission.goal()->point.y(), -1.0);
  EXPECT_THAT(mission.detail(), HasSubstr("operator goal (3.00, -1.00)"));
  EXPECT_FALSE(mission.SelectionDue(At(40.0)));  // No reselection while it stands.
  EXPECT_EQ(mission.TrackGoal(At(13.0), Eigen::Vector2d(0.0, 0.0)), GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.TrackGoal(At(14.0), Eigen::Vector2d(2.9, -1.1)),
            GoalProgress::kOperatorGoalReached);
  EXPECT_FALSE(mission.goal());
  EXPECT_EQ(mission.mode(), RobotMode::kExploring);
  EXPECT_EQ(mission.goals_reached(), 1);
  EXPECT_THAT(mission.detail(), HasSubstr("reached"));
  EXPECT_TRUE(mission.SelectionDue(At(14.0)));
  EXPECT_FALSE(mission.blacklist().Contains(Eigen::Vector2d(3.0, -1.0), At(14.0)));
}

TEST(MissionControllerTest, AGivenUpOperatorGoalIsNoFailureStreakAndBlacklistsNothing) {
  MissionControllerOptions options;
  options.max_failures = 1;  // A frontier given up would send the robot home.
  MissionController mission = Exploring(options);
  ASSERT_THAT(mission.SetOperatorGoal(At(12.0), Eigen::Vector2d(3.0, -1.0)), IsOk());
  EXPECT_EQ(mission.GiveUpGoal(At(13.0), "planning failed: no path"), GiveUpOutcome::kRetryLater);
  EXPECT_EQ(mission.mode(), RobotMode::kExploring);
  EXPECT_FALSE(mission.Waiting(At(13.0)));  // Explores again at once.
  EXPECT_EQ(mission.goals_failed(), 1);
  EXPECT_THAT(mission.detail(), HasSubstr("given up: planning failed"));
  EXPECT_FALSE(mission.blacklist().Contains(Eigen::Vector2d(3.0, -1.0), At(13.0)));
}

TEST(MissionControllerTest, OperatorGoalOnlyWhileExploringAndFinite) {
  MissionController idle(kRobot, kHome, {});
  EXPECT_THAT(idle.SetOperatorGoal(At(1.0), Eigen::Vector2d(1.0, 1.0)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("is idle")));
  MissionController mission = Exploring();
  EXPECT_THAT(mission.SetOperatorGoal(At(12.0), Eigen::Vector2d(std::nan(""), 1.0)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("finite")));
  mission.GoHome(At(13.0), "commanded");
  EXPECT_THAT(mission.SetOperatorGoal(At(14.0), Eigen::Vector2d(1.0, 1.0)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("is returning")));
  EXPECT_TRUE(mission.goal()->home);  // The way home stands.
}

TEST(MissionControllerTest, HoldKeepsTheGoalWithoutAFailureUntilMaxHold) {
  MissionControllerOptions options;
  options.progress_timeout = 12.0;
  options.max_hold = 6.0;
  MissionController mission = Exploring(options);
  ASSERT_TRUE(mission.OnFrontier(At(10.0), Eigen::Vector2d(5.0, 2.0), 0, 1));
  EXPECT_FALSE(mission.Held(At(10.0)));
  // A peer stands in the way: held for 2 s, three times, with no progress.
  for (int k = 0; k < 3; ++k) {
    const double t = 20.0 + 2.0 * k;
    ASSERT_TRUE(mission.Hold(At(t), 2.0, "waiting for robot 3"));
    EXPECT_TRUE(mission.Held(At(t + 1.0)));
    EXPECT_FALSE(mission.Held(At(t + 2.0)));
    EXPECT_EQ(mission.hold_note(), "waiting for robot 3");
    EXPECT_THAT(mission.detail(), HasSubstr("frontier at"));  // The reason stays.
  }
  // 12 s after the goal and no closer, but held until 26 s: not a lack of progress.
  EXPECT_EQ(mission.TrackGoal(At(26.0), Eigen::Vector2d(1.0, 2.0)), GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.goals_failed(), 0);
  // 6 s held in all: no more; the goal is still there to be given up.
  EXPECT_FALSE(mission.Hold(At(26.0), 2.0, "waiting for robot 3"));
  ASSERT_TRUE(mission.goal());
  EXPECT_EQ(mission.TrackGoal(At(38.5), Eigen::Vector2d(1.0, 2.0)), GoalProgress::kNoProgress);
  // A new goal has its own allowance.
  ASSERT_TRUE(mission.OnFrontier(At(40.0), Eigen::Vector2d(-5.0, 2.0), 0, 1));
  EXPECT_TRUE(mission.Hold(At(40.0), 2.0, "waiting"));
}

TEST(MissionControllerTest, ParkingInsteadOfAWalledInStartEndsDoneThere) {
  MissionController mission = Exploring();
  mission.GoHome(At(20.0), "no frontier left");
  const Eigen::Vector2d spot(2.0, 3.0);
  mission.ParkInstead(At(30.0), spot, "the start is walled in by parked robots 2, 4");
  ASSERT_TRUE(mission.goal());
  EXPECT_TRUE(mission.goal()->home);
  EXPECT_THAT(mission.detail(), HasSubstr("parking at (2.00, 3.00) instead of the start"));
  // At the start itself it is not done: the goal is the spot.
  EXPECT_EQ(mission.TrackGoal(At(31.0), kHome.translation()), GoalProgress::kOnTheWay);
  EXPECT_EQ(mission.TrackGoal(At(35.0), Eigen::Vector2d(2.1, 3.0)), GoalProgress::kHome);
  EXPECT_EQ(mission.mode(), RobotMode::kDone);
  EXPECT_EQ(mission.detail(),
            "parked at (2.00, 3.00), 1.41 m from its start: the start is walled in by parked "
            "robots 2, 4");
}

}  // namespace
}  // namespace cartomatic::node
