// harden5 (issue 18 §3, "stamps in DDS samples"): one robot's clock far ahead
// of the fleet's cannot end the mission by its time limit; the whole fleet
// ahead (a pause of the station) still moves the clock.
#include "gcs_server/station/station_clock.h"

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/testing/robot_state.h"
#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

using std::chrono::seconds;

Time T(double s) { return TimeFromSeconds(s); }

TEST(MissionClockTest, OneRobotCannotJumpTheClockTheFleetCan) {
  MissionClock clock;
  EXPECT_EQ(clock.Observe(0, T(5)), T(5));  // The only robot: taken as it comes.
  EXPECT_EQ(clock.Observe(1, T(6)), T(6));
  EXPECT_EQ(clock.Observe(1, T(50)), T(50));  // Within max_lead (60 s) of the clock.
  EXPECT_EQ(clock.Observe(0, T(3)), T(50));   // Backwards never moves it back.
  // Robot 1's clock a million seconds ahead: refused, once reported.
  EXPECT_EQ(clock.Observe(1, T(1e6)), T(50));
  EXPECT_EQ(clock.Observe(1, T(1e6 + 1)), T(50));
  EXPECT_EQ(clock.refused(), 2);
  EXPECT_TRUE(clock.TakeNewRefusals().empty());  // Not yet: it may be a pause.
  const std::vector<MissionClock::Refusal> refusals = clock.TakeNewRefusals();
  ASSERT_EQ(refusals.size(), 1u);
  EXPECT_EQ(refusals[0].robot, 1);
  EXPECT_EQ(refusals[0].ahead, T(1e6 + 1) - T(50));
  EXPECT_TRUE(clock.TakeNewRefusals().empty());  // Once per robot.
  EXPECT_EQ(clock.Observe(0, T(51)), T(51));     // The fleet's time goes on.

  // A pause of the station: every robot comes back 500 s ahead; the second
  // one to report corroborates the first and takes the clock along.
  MissionClock paused;
  paused.Observe(0, T(10));
  paused.Observe(1, T(10));
  paused.Observe(2, T(10));
  EXPECT_EQ(paused.Observe(0, T(510)), T(10));
  EXPECT_EQ(paused.Observe(1, T(510.2)), T(510));
  EXPECT_EQ(paused.Observe(2, T(510.4)), T(510.4));
  EXPECT_TRUE(paused.TakeNewRefusals().empty());
  EXPECT_TRUE(paused.TakeNewRefusals().empty()) << "a pause of the fleet is no robot's fault";
  paused.AtLeast(T(600));
  EXPECT_EQ(paused.Now(), T(600));
}

using testing::RobotState;

// On main one RobotState stamped 1e6 s (valid on the wire) moved the station's
// mission clock past the 30-minute limit: the mission ended at once.
TEST(MissionClockTest, ARobotsClockFarAheadDoesNotEndTheMission) {
  ManualClock wall{T(1.77e9)};
  GroundStation station(
      NewMemoryMissionStore(), [](const MissionCommand&) { return Status::Ok(); }, &wall);
  for (int id : {0, 1, 2}) station.OnRobotState(RobotState(id, "idle", 1.0));
  StartMissionRequest request;
  request.time_limit = seconds(1800);
  Result<MissionInfo> started = station.StartMission(request, "session 1");
  ASSERT_TRUE(started.ok()) << started.status().ToString();
  for (int k = 0; k < 10; ++k) {
    wall.Advance(seconds(1));
    for (int id : {0, 2}) station.OnRobotState(RobotState(id, "exploring", 2.0 + k));
    station.OnRobotState(RobotState(1, "exploring", 1.0e6 + k));  // A broken clock.
    station.Tick();
  }
  EXPECT_EQ(station.live_mission(), std::optional<int64_t>(started->id))
      << "one robot's clock ended the mission";
  ASSERT_TRUE(station.FlushStore().ok());
  Result<std::vector<EventRow>> events = station.Events(started->id);
  ASSERT_TRUE(events.ok());
  int alerts = 0;
  for (const EventRow& e : *events) {
    if (e.kind == "alert" && e.message.find("robot 1's clock is") != std::string::npos) ++alerts;
  }
  EXPECT_EQ(alerts, 1);
  // The fleet's own time still ends it by the limit.
  for (int id : {0, 1, 2}) station.OnRobotState(RobotState(id, "exploring", 1900.0));
  station.Tick();
  EXPECT_EQ(station.live_mission(), std::nullopt);
  const Result<MissionInfo> info = station.Mission(started->id);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->end, MissionEnd::kTimeLimit);
}

}  // namespace
}  // namespace cartomatic::gcs
