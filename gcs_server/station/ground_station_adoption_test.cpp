// A ground station that starts after the mission began adopts it from the
// fleet's MissionCommand history (ground_station_adoption.cpp,
// docs/operations.md "A station that starts late").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/testing/room_scan.h"
#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

using ::testing::HasSubstr;

Time T(double seconds) { return TimeFromSeconds(seconds); }

Keyframe BoxKeyframe(uint32_t seq, double t, const Pose2& pose) {
  Keyframe k;
  k.seq = seq;
  k.stamp = T(t);
  k.pose = pose;
  k.scan = testing::RoomScan(pose, 6, 4);  // A 6 m x 4 m box.
  k.scan.stamp = k.stamp;
  return k;
}

RobotStatus State(int id, RobotMode mode, double t, uint32_t recorded) {
  RobotStatus s;
  s.robot = id;
  s.mode = mode;
  s.stamp = T(t);
  s.pose = Pose2(1.0 + id, 1.0, 0.0);
  s.keyframes_recorded = recorded;
  return s;
}

MissionCommand Start(uint32_t mission, double stamp_s, int robot = kAllRobots) {
  MissionCommand c = MissionCommand::Of(MissionCommandKind::kStart, robot);
  c.mission_id = mission;
  c.time_limit = std::chrono::seconds(900);
  c.strategy = "minpos";
  c.stamp = T(stamp_s);
  return c;
}

class CountingSink : public LiveOutput {
 public:
  void PublishFleet(const FleetState& state) override { fleet.push_back(state); }
  void Publish(const LiveMessage& message) override {
    if (const auto* e = std::get_if<EventRow>(&message)) events.push_back(*e);
    if (const auto* m = std::get_if<MissionInfo>(&message)) missions.push_back(*m);
  }
  void PublishTiles(int64_t, const TileBatch&) override {}
  bool HasEvent(const std::string& text) const {
    for (const EventRow& e : events) {
      if (e.message.find(text) != std::string::npos) return true;
    }
    return false;
  }
  std::vector<FleetState> fleet;
  std::vector<EventRow> events;
  std::vector<MissionInfo> missions;
};

class LateStationTest : public ::testing::Test {
 protected:
  explicit LateStationTest(std::unique_ptr<MissionStore> store = NewMemoryMissionStore())
      : store_(store.get()),
        station_(
            std::move(store),
            [this](const MissionCommand& c) {
              commands_.push_back(c);
              return Status::Ok();
            },
            &clock_) {
    station_.SetLiveSink(&sink_);
    station_.SetRequestSink([this](const KeyframeRequest& r) {
      requests_.push_back(r);
      return Status::Ok();
    });
  }
  void Advance(double s) { clock_.Advance(FromSeconds(s)); }
  // What the station gets from the durable topics as it joins at mission
  // time 40 s: the robots' last states and the mission's start (at 10 s).
  void JoinRunningMission() {
    station_.OnRobotState(State(0, RobotMode::kExploring, 40.0, 3));
    station_.OnRobotState(State(1, RobotMode::kExploring, 40.0, 2));
    station_.OnMissionCommand(Start(1, 10.0));
  }

  ManualClock clock_{T(1.77e9)};
  MissionStore* store_;  // Owned by station_.
  std::vector<MissionCommand> commands_;
  std::vector<KeyframeRequest> requests_;
  CountingSink sink_;
  GroundStation station_;
};

TEST_F(LateStationTest, AdoptsTheRunningMissionAndCollectsEveryKeyframe) {
  JoinRunningMission();
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());  // Settling: the other commands may come.
  Advance(1.5);
  station_.Tick();
  ASSERT_EQ(station_.live_mission(), 1);  // The fleet's id, not the store's next one.
  Result<MissionInfo> mission = station_.Mission(1);
  ASSERT_TRUE(mission.ok());
  EXPECT_EQ(mission->state, MissionState::kRunning);
  EXPECT_EQ(mission->robots, (std::vector<int>{0, 1}));
  EXPECT_EQ(mission->started, T(10.0));
  EXPECT_EQ(mission->adopted, T(40.0));
  EXPECT_EQ(mission->time_limit, std::chrono::seconds(900));
  EXPECT_EQ(mission->strategy, "minpos");
  EXPECT_EQ(mission->elapsed, std::chrono::seconds(30));
  EXPECT_TRUE(commands_.empty());  // The robots run it already: nothing re-sent.
  EXPECT_TRUE(sink_.HasEvent("mission 1 adopted"));
  ASSERT_FALSE(sink_.missions.empty());
  EXPECT_EQ(sink_.missions.back().adopted, T(40.0));  // The dashboard is told.
  // The record, with when it was adopted, is in the store.
  Result<MissionRow> row = store_->GetMission(1);
  ASSERT_TRUE(row.ok());
  EXPECT_EQ(row->adopted_t, 40.0);

  // Everything the robots recorded before is asked for, at the first Tick.
  ASSERT_EQ(requests_.size(), 2u);
  EXPECT_EQ(requests_[0].robot, 0);
  EXPECT_EQ(requests_[0].ranges, (std::vector<SeqRange>{{0, 3}}));
  EXPECT_EQ(requests_[1].robot, 1);
  EXPECT_EQ(requests_[1].ranges, (std::vector<SeqRange>{{0, 2}}));
  station_.OnKeyframe(0, BoxKeyframe(0, 11.0, Pose2(2, 1.5, 0)));
  station_.OnKeyframe(0, BoxKeyframe(1, 20.0, Pose2(3, 2.0, 0.5)));
  station_.OnKeyframe(0, BoxKeyframe(2, 30.0, Pose2(4, 2.5, 1.0)));
  station_.OnKeyframe(1, BoxKeyframe(0, 12.0, Pose2(2, 2.0, 0)));
  station_.OnKeyframe(1, BoxKeyframe(1, 25.0, Pose2(3, 1.5, 0)));
  station_.OnRobotState(State(0, RobotMode::kExploring, 43.0, 3));  // The next coverage sample.
  station_.Tick();
  mission = station_.Mission(1);
  ASSERT_EQ(mission->keyframes.size(), 2u);
  for (const KeyframeCount& k : mission->keyframes) {
    EXPECT_EQ(k.missing, 0u) << "robot " << k.robot;
    EXPECT_EQ(k.stored, k.recorded) << "robot " << k.robot;
  }
  EXPECT_EQ(mission->map_keyframes, 5);
  EXPECT_GT(mission->explored_m2, 15.0);  // Most of the 6 m x 4 m box.

  // It ends like any other: the robots done after the start.
  station_.OnRobotState(State(0, RobotMode::kDone, 60.0, 3));
  station_.OnRobotState(State(1, RobotMode::kDone, 60.0, 2));
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
  ASSERT_TRUE(station_.FlushStore().ok());
  row = store_->GetMission(1);
  ASSERT_TRUE(row.ok());
  EXPECT_EQ(row->state, "finished");
  EXPECT_EQ(row->end_reason, "all_finished");
  EXPECT_EQ(row->adopted_t, 40.0);
  Result<std::vector<KeyframeRow>> stored = store_->Keyframes(1);
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->size(), 5u);
  // Its history delivered again (a DDS reconnection) adopts nothing.
  station_.OnMissionCommand(Start(1, 10.0));
  Advance(2.0);
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
}

TEST_F(LateStationTest, TheLateStationAbortsTheAdoptedMission) {
  JoinRunningMission();
  Advance(1.5);
  station_.Tick();
  ASSERT_EQ(station_.live_mission(), 1);
  Result<MissionInfo> aborted = station_.AbortMission(1, "session 3");
  ASSERT_TRUE(aborted.ok()) << aborted.status().ToString();
  EXPECT_EQ(aborted->state, MissionState::kAborted);
  ASSERT_EQ(commands_.size(), 1u);
  EXPECT_EQ(commands_[0].kind, MissionCommandKind::kAbort);
  EXPECT_EQ(commands_[0].mission_id, 1u);  // The id the robots know it by.
  EXPECT_EQ(commands_[0].robot, kAllRobots);
  // Its own abort, back from the bus, changes nothing.
  MissionCommand echo = commands_[0];
  station_.OnMissionCommand(echo);
  EXPECT_EQ(station_.Mission(1)->end, MissionEnd::kAborted);
  EXPECT_FALSE(sink_.HasEvent("seen on the bus"));
}

TEST_F(LateStationTest, AnAbortFromElsewhereEndsTheAdoptedMission) {
  JoinRunningMission();
  Advance(1.5);
  station_.Tick();
  ASSERT_EQ(station_.live_mission(), 1);
  MissionCommand abort = MissionCommand::Of(MissionCommandKind::kAbort);
  abort.mission_id = 1;
  station_.OnMissionCommand(abort);  // The runner published it itself.
  EXPECT_FALSE(station_.live_mission());
  EXPECT_EQ(station_.Mission(1)->end, MissionEnd::kAborted);
  EXPECT_TRUE(sink_.HasEvent("abort of mission 1 seen on the bus"));
  EXPECT_TRUE(commands_.empty());
}

TEST_F(LateStationTest, AMissionThatEndedBeforeIsAdoptedToCollectItsKeyframes) {
  station_.OnRobotState(State(0, RobotMode::kAborted, 80.0, 2));
  station_.OnMissionCommand(Start(1, 10.0));
  MissionCommand abort = MissionCommand::Of(MissionCommandKind::kAbort);
  abort.mission_id = 1;
  station_.OnMissionCommand(abort);
  Advance(1.5);
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
  Result<MissionInfo> mission = station_.Mission(1);
  ASSERT_TRUE(mission.ok());
  EXPECT_EQ(mission->end, MissionEnd::kAborted);
  EXPECT_TRUE(mission->adopted);
  // Its keyframes are still asked for and stored.
  Advance(0.1);
  station_.Tick();
  ASSERT_FALSE(requests_.empty());
  EXPECT_EQ(requests_.back().ranges, (std::vector<SeqRange>{{0, 2}}));
  station_.OnKeyframe(0, BoxKeyframe(0, 11.0, Pose2(2, 1.5, 0)));
  station_.OnKeyframe(0, BoxKeyframe(1, 20.0, Pose2(3, 2.0, 0.5)));
  station_.Tick();
  EXPECT_EQ(station_.Mission(1)->keyframes.at(0).missing, 0u);
  EXPECT_TRUE(commands_.empty());  // Nothing sent to the robots.
}

TEST_F(LateStationTest, ItsOwnMissionIsNotAdopted) {
  station_.OnRobotState(State(0, RobotMode::kIdle, 1.0, 0));
  Result<MissionInfo> started = station_.StartMission({}, "session 1");
  ASSERT_TRUE(started.ok());
  ASSERT_EQ(commands_.size(), 1u);
  station_.OnMissionCommand(commands_[0]);  // Its own start, back from the bus.
  Advance(2.0);
  station_.Tick();
  EXPECT_EQ(station_.live_mission(), started->id);
  EXPECT_FALSE(station_.Mission(started->id)->adopted);
  EXPECT_FALSE(sink_.HasEvent("adopted"));
}

TEST_F(LateStationTest, StartWithoutALiveRobotIsNotAdopted) {
  station_.OnMissionCommand(Start(1, 10.0));
  Advance(1.5);
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
  EXPECT_TRUE(sink_.HasEvent("none of its robots is alive here: not adopted"));
}

// The store already holds a mission with the fleet's id (a headless run on a
// station used before): refused with an alert, never merged into it.
class LateStationConflictTest : public LateStationTest {
 protected:
  static std::unique_ptr<MissionStore> StoreWithMissionOne() {
    std::unique_ptr<MissionStore> store = NewMemoryMissionStore();
    MissionRow row;
    row.state = "finished";
    EXPECT_EQ(store->CreateMission(row).value(), 1);
    return store;
  }
  LateStationConflictTest() : LateStationTest(StoreWithMissionOne()) {}
};

TEST_F(LateStationConflictTest, TakenIdIsRefusedWithAnAlert) {
  JoinRunningMission();
  Advance(1.5);
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
  ASSERT_FALSE(sink_.events.empty());
  bool alert = false;
  for (const EventRow& e : sink_.events) {
    if (e.kind == "alert" && e.severity == "error") {
      alert = true;
      EXPECT_THAT(e.message, HasSubstr("cannot adopt mission 1"));
      EXPECT_THAT(e.message, HasSubstr("exists"));
    }
  }
  EXPECT_TRUE(alert);
  EXPECT_EQ(store_->GetMission(1)->state, "finished");  // Untouched.
  // A start from the dashboard still works (the store's next id).
  Result<MissionInfo> started = station_.StartMission({}, "session 1");
  ASSERT_TRUE(started.ok()) << started.status().ToString();
  EXPECT_EQ(started->id, 2);
}

}  // namespace
}  // namespace cartomatic::gcs
