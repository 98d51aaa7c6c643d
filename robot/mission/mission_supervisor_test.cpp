// The mission supervisor's stage machine without processes: a fake world
// records what it is asked to do, a manual clock stands in for wall time, and
// the fleet's reports are hand-made.
#include "robot/mission/mission_supervisor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>

#include "shared/testing/matchers.h"

namespace cartomatic::mission {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using testing::IsOk;
using ::testing::Optional;

class FakeWorld : public SupervisorActions {
 public:
  Status Publish(const MissionCommand& command) override {
    published.push_back(command);
    return Status::Ok();
  }
  Status RequestStart(const MissionCommand& start, int robots) override {
    start_requests.push_back({start, robots});
    if (start_replies.empty()) return Status::Ok();
    Status s = start_replies.front();
    start_replies.erase(start_replies.begin());
    return s;
  }
  Status RequestAbort(uint32_t mission_id) override {
    abort_requests.push_back(mission_id);
    return Status::Ok();
  }
  void PromptOperator() override { ++prompts; }
  void KillRobot(int robot) override { killed.push_back(robot); }
  void Note(const std::string& line) override { notes.push_back(line); }

  std::vector<MissionCommand> published;
  std::vector<std::pair<MissionCommand, int>> start_requests;
  std::vector<Status> start_replies;  // Replies to the next RequestStarts; then Ok.
  std::vector<uint32_t> abort_requests;
  std::vector<int> killed;
  int prompts = 0;
  std::vector<std::string> notes;
};

// A mission of `robots` robots, 60 s simulated, in a 2 m x 2 m reachable area.
class SupervisorTest : public ::testing::Test {
 protected:
  MissionSupervisorOptions Options(int robots) {
    MissionSupervisorOptions o;
    o.monitor.robots = robots;
    o.monitor.time_limit = std::chrono::seconds(60);
    o.strategy = "minpos";
    o.logs = "out/logs";
    return o;
  }

  void Make(const MissionSupervisorOptions& options) {
    supervisor_ = std::make_unique<MissionSupervisor>(
        Grid2D<uint8_t>(MapLimits(0.1, Eigen::Vector2d::Zero(), 20, 20), 1), options, &world_,
        &wall_);
  }

  // Simulated time `t` with every robot in `modes` reporting, then a Step.
  void Tick(double t, const std::vector<RobotMode>& modes) {
    supervisor_->OnClock(TimeFromSeconds(t));
    for (size_t r = 0; r < modes.size(); ++r) {
      RobotReport report;
      report.robot = static_cast<int>(r);
      report.stamp = TimeFromSeconds(t);
      report.mode = modes[r];
      ASSERT_THAT(supervisor_->OnRobotReport(report), IsOk());
    }
    supervisor_->Step();
  }

  std::string Outcome() const {
    return supervisor_->outcome() ? std::string(MissionOutcomeName(*supervisor_->outcome()))
                                  : "none";
  }

  FakeWorld world_;
  ManualClock wall_;
  std::unique_ptr<MissionSupervisor> supervisor_;
};

constexpr RobotMode kIdle = RobotMode::kIdle;
constexpr RobotMode kExploring = RobotMode::kExploring;
constexpr RobotMode kDone = RobotMode::kDone;
constexpr RobotMode kAborted = RobotMode::kAborted;

TEST_F(SupervisorTest, RobotsThatNeverComeUpEndTheStartupAtTheTimeout) {
  Make(Options(2));
  Tick(0.0, {kIdle});  // Robot 1 stays silent.
  wall_.Advance(std::chrono::seconds(119));
  supervisor_->Step();
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kStartup);
  EXPECT_THAT(world_.notes, ::testing::Contains(HasSubstr("1 of 2 robots reported")));

  wall_.Advance(std::chrono::seconds(2));
  supervisor_->Step();
  EXPECT_TRUE(supervisor_->over());
  EXPECT_EQ(Outcome(), "startup_failed");
  EXPECT_THAT(supervisor_->failure(), HasSubstr("robot_1 (silent)"));
  EXPECT_THAT(supervisor_->failure(), HasSubstr("see out/logs"));
  EXPECT_THAT(world_.published, IsEmpty());
  EXPECT_FALSE(supervisor_->monitor().started());
}

TEST_F(SupervisorTest, WithoutAClockTheStartupFailureNamesTheSimulator) {
  Make(Options(1));
  wall_.Advance(std::chrono::seconds(121));
  supervisor_->Step();
  EXPECT_EQ(Outcome(), "startup_failed");
  EXPECT_THAT(supervisor_->failure(), HasSubstr("sim (no SimClock)"));
}

TEST_F(SupervisorTest, KeepGoingStartsWithTheRobotsThatCameUp) {
  MissionSupervisorOptions o = Options(3);
  o.keep_going = true;
  Make(o);
  Tick(0.0, {kIdle, kIdle});
  wall_.Advance(std::chrono::seconds(121));
  supervisor_->Step();
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kRunning);
  EXPECT_TRUE(supervisor_->monitor().robot(2).lost);
  EXPECT_EQ(supervisor_->monitor().robot(2).lost_reason, "never reported");
  ASSERT_EQ(world_.published.size(), 1u);
}

TEST_F(SupervisorTest, AllIdleStartsAndAllFinalFinishesWithAllFinished) {
  Make(Options(2));
  Tick(0.0, {kIdle, kExploring});  // Not every robot is idle: no start.
  EXPECT_THAT(world_.published, IsEmpty());
  Tick(0.5, {kIdle, kIdle});
  ASSERT_EQ(world_.published.size(), 1u);
  const MissionCommand& start = world_.published[0];
  EXPECT_EQ(start.kind, MissionCommandKind::kStart);
  EXPECT_EQ(start.mission_id, 1u);
  EXPECT_EQ(start.robot, kAllRobots);
  EXPECT_THAT(start.time_limit, Optional(Duration(std::chrono::seconds(60))));
  EXPECT_THAT(start.strategy, Optional(std::string("minpos")));
  EXPECT_EQ(start.stamp, TimeFromSeconds(0.5));
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kRunning);

  wall_.Advance(std::chrono::seconds(4));
  Tick(10.5, {kDone, kExploring});
  EXPECT_FALSE(supervisor_->over());
  // The progress note, every 10 simulated seconds.
  EXPECT_THAT(world_.notes, ::testing::Contains(HasSubstr("[done exploring]  x2.50 real time")));
  Tick(20.5, {kDone, kDone});
  EXPECT_TRUE(supervisor_->over());
  EXPECT_THAT(supervisor_->outcome(), Optional(MissionOutcome(MissionEnd::kAllFinished)));
  EXPECT_TRUE(supervisor_->failure().empty());
  EXPECT_EQ(supervisor_->interrupted_by(), 0);
  EXPECT_DOUBLE_EQ(supervisor_->mission_wall_seconds(), 4.0);
}

TEST_F(SupervisorTest, ALostRobotCountsAsFinished) {
  Make(Options(2));
  Tick(0.0, {kIdle, kIdle});
  supervisor_->OnRobotProcessExit(1, "robot_1 (pid 7) killed by SIGKILL");
  Tick(1.0, {kDone});
  EXPECT_EQ(Outcome(), "all_finished");
  EXPECT_EQ(supervisor_->monitor().robot(1).lost_reason, "robot_1 (pid 7) killed by SIGKILL");
}

TEST_F(SupervisorTest, TheTimeLimitEndsTheMission) {
  Make(Options(1));
  Tick(2.0, {kIdle});
  Tick(61.0, {kExploring});
  EXPECT_FALSE(supervisor_->over());
  Tick(62.0, {kExploring});
  EXPECT_THAT(supervisor_->outcome(), Optional(MissionOutcome(MissionEnd::kTimeLimit)));
}

TEST_F(SupervisorTest, ASignalAbortsThenEndsInterruptedOnceTheRobotsStopped) {
  Make(Options(2));
  Tick(0.0, {kIdle, kIdle});
  Tick(5.0, {kExploring, kExploring});
  supervisor_->OnInterrupt(SIGINT);
  supervisor_->OnInterrupt(SIGTERM);  // Only the first counts.
  EXPECT_EQ(supervisor_->interrupted_by(), SIGINT);
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kAborting);
  ASSERT_EQ(world_.published.size(), 2u);
  EXPECT_EQ(world_.published[1].kind, MissionCommandKind::kAbort);
  EXPECT_EQ(supervisor_->monitor().abort_time(), TimeFromSeconds(5.0));

  Tick(5.5, {kAborted, kAborted});  // Stopped, but watched for abort_settle (2 s).
  EXPECT_FALSE(supervisor_->over());
  Tick(7.0, {kAborted, kAborted});
  EXPECT_THAT(supervisor_->outcome(), Optional(MissionOutcome(MissionEnd::kInterrupted)));
  EXPECT_TRUE(supervisor_->failure().empty());
}

TEST_F(SupervisorTest, ASignalDuringTheStartupEndsItAtOnce) {
  Make(Options(1));
  supervisor_->OnInterrupt(SIGTERM);
  EXPECT_EQ(Outcome(), "interrupted");
  EXPECT_THAT(world_.published, IsEmpty());
}

TEST_F(SupervisorTest, AnAbortThatRobotsDoNotFollowEndsAfterTheWallTimeout) {
  MissionSupervisorOptions o = Options(1);
  o.abort_after = std::chrono::seconds(3);
  Make(o);
  Tick(0.0, {kIdle});
  Tick(3.0, {kExploring});
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kAborting);
  wall_.Advance(std::chrono::seconds(31));
  Tick(4.0, {kExploring});
  EXPECT_EQ(Outcome(), "aborted");
  EXPECT_THAT(world_.notes, ::testing::Contains(HasSubstr("did not all stop within 30 s")));
}

TEST_F(SupervisorTest, KillHookKillsTheRobotOnceAtItsTime) {
  MissionSupervisorOptions o = Options(2);
  o.kill_robot_after = std::make_pair(1, Duration(std::chrono::seconds(30)));
  Make(o);
  Tick(0.0, {kIdle, kIdle});
  Tick(29.0, {kExploring, kExploring});
  EXPECT_THAT(world_.killed, IsEmpty());
  Tick(30.0, {kExploring, kExploring});
  Tick(31.0, {kExploring, kExploring});
  EXPECT_THAT(world_.killed, ElementsAre(1));
}

TEST_F(SupervisorTest, WithAStationItAsksForTheStartRetriesWhileNotReadyAndFollowsTheCommand) {
  MissionSupervisorOptions o = Options(2);
  o.via_station = true;
  Make(o);
  world_.start_replies = {UnavailableError("503: fewer live robots than asked")};
  Tick(0.0, {kIdle, kIdle});
  ASSERT_EQ(world_.start_requests.size(), 1u);
  EXPECT_EQ(world_.start_requests[0].second, 2);
  Tick(0.1, {kIdle, kIdle});  // Too soon to ask again.
  EXPECT_EQ(world_.start_requests.size(), 1u);
  wall_.Advance(std::chrono::milliseconds(500));
  Tick(0.2, {kIdle, kIdle});
  EXPECT_EQ(world_.start_requests.size(), 2u);  // Accepted this time.
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kStartup);
  EXPECT_THAT(world_.published, IsEmpty());  // The station publishes, not the supervisor.

  // The station's start for robot 0 only: robot 1 is not in the mission.
  MissionCommand start = MissionCommand::Of(MissionCommandKind::kStart, 0);
  start.mission_id = 4;
  supervisor_->OnCommandObserved(start);
  Tick(0.3, {kIdle, kIdle});
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kStartup);  // Waits for others.
  wall_.Advance(std::chrono::milliseconds(600));
  Tick(0.4, {kIdle, kIdle});
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kRunning);
  EXPECT_EQ(supervisor_->mission_id(), 4u);
  EXPECT_TRUE(supervisor_->monitor().robot(1).lost);

  // Our abort goes to the station, by its mission id.
  supervisor_->OnInterrupt(SIGINT);
  EXPECT_THAT(world_.abort_requests, ElementsAre(4u));
  EXPECT_THAT(world_.published, IsEmpty());
}

TEST_F(SupervisorTest, AStationThatRefusesTheStartFailsTheRun) {
  MissionSupervisorOptions o = Options(1);
  o.via_station = true;
  Make(o);
  world_.start_replies = {FailedPreconditionError("409: a mission is running")};
  Tick(0.0, {kIdle});
  EXPECT_EQ(Outcome(), "failed");
  EXPECT_THAT(supervisor_->failure(), HasSubstr("refused the start: FAILED_PRECONDITION"));
}

TEST_F(SupervisorTest, AnOperatorAbortSeenOnTheBusEndsAborted) {
  MissionSupervisorOptions o = Options(1);
  o.via_station = true;
  o.operator_start = true;
  Make(o);
  Tick(0.0, {kIdle});
  Tick(0.5, {kIdle});
  EXPECT_EQ(world_.prompts, 1);  // Once.
  EXPECT_THAT(world_.start_requests, IsEmpty());

  MissionCommand start = MissionCommand::Of(MissionCommandKind::kStart);
  start.mission_id = 2;
  MissionCommand old_start = start;
  old_start.mission_id = 1;  // An earlier mission's command from the history.
  supervisor_->OnCommandObserved(start);
  supervisor_->OnCommandObserved(old_start);
  Tick(1.0, {kIdle});
  ASSERT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kRunning);
  EXPECT_EQ(supervisor_->mission_id(), 2u);

  MissionCommand abort = MissionCommand::Of(MissionCommandKind::kAbort);
  abort.mission_id = 2;
  supervisor_->OnCommandObserved(abort);
  Tick(5.0, {kExploring});
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kAborting);
  // The abort is the station's: neither asked for nor published again.
  EXPECT_THAT(world_.abort_requests, IsEmpty());
  EXPECT_THAT(world_.published, IsEmpty());
  Tick(7.5, {kAborted});
  EXPECT_THAT(supervisor_->outcome(), Optional(MissionOutcome(MissionEnd::kAborted)));
}

// Issue 17 §6: a placement before the start is handed to the launcher once
// (the history brings it again); after a restart the startup begins anew
// (the old clock and robots forgotten); one seen once running is refused.
TEST_F(SupervisorTest, APlacementBeforeTheStartIsTakenOnceAndRefusedOnceRunning) {
  MissionSupervisorOptions o = Options(2);
  o.via_station = true;
  o.operator_start = true;
  Make(o);
  Tick(0.0, {kIdle, kIdle});
  ASSERT_TRUE(supervisor_->ReadyToStart());
  MissionCommand place = MissionCommand::Of(MissionCommandKind::kPlace);
  place.place = StartPlacement{17, Eigen::Vector2d(4.0, 2.5), 1.5};
  supervisor_->OnCommandObserved(place);
  supervisor_->OnCommandObserved(place);  // The durable history again.
  const std::optional<StartPlacement> taken = supervisor_->TakePlacement();
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->id, 17u);
  EXPECT_EQ(taken->point, Eigen::Vector2d(4.0, 2.5));
  EXPECT_FALSE(supervisor_->TakePlacement().has_value());

  // The launcher restarted the fleet: nothing is known of it until it reports.
  wall_.Advance(std::chrono::seconds(100));
  supervisor_->RestartStartup(Grid2D<uint8_t>(MapLimits(0.1, Eigen::Vector2d::Zero(), 20, 20), 1));
  EXPECT_FALSE(supervisor_->ReadyToStart());
  EXPECT_EQ(supervisor_->monitor().robots_seen(), 0);
  wall_.Advance(std::chrono::seconds(100));  // The startup timeout counts from the restart.
  supervisor_->Step();
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kStartup);
  Tick(0.0, {kIdle, kIdle});
  EXPECT_TRUE(supervisor_->ReadyToStart());

  MissionCommand start = MissionCommand::Of(MissionCommandKind::kStart);
  start.mission_id = 1;
  supervisor_->OnCommandObserved(start);
  Tick(0.5, {kIdle, kIdle});
  ASSERT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kRunning);
  place.place->id = 18;
  supervisor_->OnCommandObserved(place);
  EXPECT_FALSE(supervisor_->TakePlacement().has_value());
  const auto refused = supervisor_->TakeRefusedPlacement();
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->first.id, 18u);
  EXPECT_THAT(refused->second, HasSubstr("a mission is running"));
}

// --station-late: the supervisor starts the mission over DDS itself; the
// station, up later, adopts it. Its abort is followed, ours asked of it.
TEST_F(SupervisorTest, WithALateStationItStartsOverDdsAndFollowsTheStationsAbort) {
  MissionSupervisorOptions o = Options(1);
  o.station_late = true;
  Make(o);
  Tick(0.0, {kIdle});
  ASSERT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kRunning);
  ASSERT_EQ(world_.published.size(), 1u);  // Started over DDS, not through a station.
  EXPECT_EQ(world_.published[0].kind, MissionCommandKind::kStart);
  EXPECT_THAT(world_.start_requests, IsEmpty());
  supervisor_->OnCommandObserved(world_.published[0]);  // Our start, back from the bus.
  MissionCommand other = MissionCommand::Of(MissionCommandKind::kAbort);
  other.mission_id = 9;  // Another mission's abort.
  supervisor_->OnCommandObserved(other);
  Tick(3.0, {kExploring});
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kRunning);

  MissionCommand abort = MissionCommand::Of(MissionCommandKind::kAbort);
  abort.mission_id = supervisor_->mission_id();  // The late station's, from the dashboard.
  supervisor_->OnCommandObserved(abort);
  Tick(5.0, {kExploring});
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kAborting);
  EXPECT_THAT(world_.abort_requests, IsEmpty());
  EXPECT_EQ(world_.published.size(), 1u);  // Not published again.
  Tick(7.5, {kAborted});
  EXPECT_THAT(supervisor_->outcome(), Optional(MissionOutcome(MissionEnd::kAborted)));

  // An abort of its own (the test hook) is asked of the station first.
  o.abort_after = std::chrono::seconds(2);
  Make(o);
  Tick(0.0, {kIdle});
  Tick(2.5, {kExploring});
  EXPECT_EQ(supervisor_->stage(), MissionSupervisor::Stage::kAborting);
  EXPECT_THAT(world_.abort_requests, ElementsAre(1u));
}

TEST_F(SupervisorTest, ProcessFailuresEndTheRunWithTheirReason) {
  Make(Options(1));
  Tick(0.0, {kIdle});
  supervisor_->OnSimulatorExit(/*clean=*/false, "sim (pid 3) killed by SIGSEGV");
  EXPECT_EQ(Outcome(), "sim_crashed");
  EXPECT_EQ(supervisor_->failure(), "the simulator crashed: sim (pid 3) killed by SIGSEGV");
  supervisor_->OnStationExit("gcs (pid 4) exited with code 1");  // Already over: ignored.
  EXPECT_EQ(Outcome(), "sim_crashed");

  Make(Options(1));
  supervisor_->OnSimulatorExit(/*clean=*/true, "sim (pid 3) exited with code 0");
  EXPECT_EQ(Outcome(), "sim_ended");
  EXPECT_TRUE(supervisor_->failure().empty());

  Make(Options(1));
  supervisor_->OnStationExit("gcs (pid 4) exited with code 1");
  EXPECT_EQ(Outcome(), "gcs_crashed");

  Make(Options(1));
  supervisor_->OnTransportFailure(InternalError("dds_waitset_wait: Error"));
  EXPECT_EQ(Outcome(), "failed");
  EXPECT_THAT(supervisor_->failure(), HasSubstr("DDS: INTERNAL"));
}

}  // namespace
}  // namespace cartomatic::mission
