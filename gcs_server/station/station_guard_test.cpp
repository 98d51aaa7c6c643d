// Issue 18 §2, a station that protects itself: far keyframes refused and
// counted, a resumed mission whose robots never come back ends, security
// events are alerts, and requests do not wait behind the map's work.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <vector>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/testing/robot_state.h"
#include "gcs_server/station/testing/room_scan.h"
#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

Time T(double seconds) { return TimeFromSeconds(seconds); }

Keyframe BoxKeyframe(uint32_t seq, double t, const Pose2& pose, const Pose2& room_at) {
  Keyframe k;
  k.seq = seq;
  k.stamp = T(t);
  k.pose = pose;
  k.scan = testing::RoomScan(room_at, 6, 4);  // The box as seen from room_at.
  k.scan.stamp = k.stamp;
  return k;
}

using testing::RobotState;

StartMissionRequest Request() {
  StartMissionRequest r;
  r.time_limit = std::chrono::seconds(1800);
  return r;
}

Status NoCommands(const MissionCommand&) { return Status::Ok(); }

std::vector<EventRow> Alerts(GroundStation& station, int64_t mission) {
  EXPECT_TRUE(station.FlushStore().ok());
  Result<std::vector<EventRow>> events = station.Events(mission);
  EXPECT_TRUE(events.ok());
  std::vector<EventRow> alerts;
  for (const EventRow& e : *events) {
    if (e.kind == "alert") alerts.push_back(e);
  }
  return alerts;
}

// The first bullet: a keyframe 1 km (then 1.5 km) away took the
// station down. Refused now, counted in the mission's state, alerted, stored.
TEST(StationGuardTest, FarKeyframesAreRefusedCountedAndAlerted) {
  ManualClock clock{T(1.77e9)};
  GroundStationOptions options;
  options.optimize_map = false;
  GroundStation station(NewMemoryMissionStore(), NoCommands, &clock, options);
  station.OnRobotState(RobotState(0, "idle", 1.0));
  Result<MissionInfo> started = station.StartMission(Request(), "session 1");
  ASSERT_TRUE(started.ok());
  station.OnRobotState(RobotState(0, "exploring", 2.0));
  const Pose2 home(2.0, 1.5, 0.0);
  station.OnKeyframe(0, BoxKeyframe(0, 2.0, home, home));
  station.Tick();
  const Result<Grid2D<uint8_t>> before = station.MissionMap(started->id);
  ASSERT_TRUE(before.ok());
  const auto t0 = std::chrono::steady_clock::now();
  station.OnKeyframe(0, BoxKeyframe(1, 3.0, Pose2(1000.0, 1.5, 0.0), home));
  station.OnKeyframe(0, BoxKeyframe(2, 4.0, Pose2(1500.0, 1.5, 0.0), home));
  station.Tick();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("two far keyframes and a tick: %.3f s\n", took);
  EXPECT_LT(took, 5.0) << "before: 15 s under the lock, 5.2 GB, then an abort at 1.5 km";
  const Result<Grid2D<uint8_t>> after = station.MissionMap(started->id);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->limits().width(), before->limits().width());
  EXPECT_EQ(after->limits().height(), before->limits().height());
  const Result<MissionInfo> info = station.Mission(started->id);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->refused_keyframes, 2);
  EXPECT_EQ(info->map_keyframes, 1);
  const std::vector<EventRow> alerts = Alerts(station, started->id);
  ASSERT_EQ(alerts.size(), 2u);
  EXPECT_NE(alerts[0].message.find("over the cap"), std::string::npos) << alerts[0].message;
  EXPECT_NE(alerts[1].message.find("(2 refused)"), std::string::npos) << alerts[1].message;
  // Stored all the same (counted as recorded and stored, not lost).
  EXPECT_EQ(info->keyframes.at(0).stored, 3u);
}

TEST(StationGuardTest, SecurityEventsAreAlertsWithoutAMissionToo) {
  ManualClock clock{T(1.77e9)};
  GroundStation station(NewMemoryMissionStore(), NoCommands, &clock);
  station.RecordSecurityEvent("wrong token (login) from 10.0.0.7, 1 in a row");
  const std::vector<EventRow> alerts = Alerts(station, 0);
  ASSERT_EQ(alerts.size(), 1u);
  EXPECT_EQ(alerts[0].message, "security: wrong token (login) from 10.0.0.7, 1 in a row");
  EXPECT_EQ(alerts[0].severity, "warning");
}

// Issue 18 §3 found a restarted station showing the mission "running"
// forever when its robots never came back (elapsed frozen, starts refused
// with 409). They are lost after resume_absent_after; the mission ends by
// its rules (all lost: all_finished) and a new one may start.
TEST(StationGuardTest, ResumedMissionWhoseRobotsNeverReappearEnds) {
  const std::string dir = ::testing::TempDir() + "gcs_guard_resume_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = dir + "/missions.db";
  int64_t id = 0;
  {
    ManualClock clock{T(1.77e9)};
    Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(db);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    GroundStation station(std::move(store).value(), NoCommands, &clock);
    station.OnRobotState(RobotState(0, "idle", 1.0));
    station.OnRobotState(RobotState(1, "idle", 1.0));
    Result<MissionInfo> started = station.StartMission(Request(), "session 1");
    ASSERT_TRUE(started.ok());
    id = started->id;
    station.OnKeyframe(0, BoxKeyframe(0, 2.0, Pose2(2, 1.5, 0), Pose2(2, 1.5, 0)));
    station.Tick();
    ASSERT_TRUE(station.FlushStore().ok());
    // Destroyed without ending the mission: as after a crash, it is running.
  }
  ManualClock clock{T(1.77e9 + 100)};
  Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(db);
  ASSERT_TRUE(store.ok());
  GroundStationOptions options;
  options.resume_absent_after = std::chrono::seconds(30);
  GroundStation station(std::move(store).value(), NoCommands, &clock, options);
  ASSERT_TRUE(station.Resume().ok());
  ASSERT_EQ(station.live_mission(), std::optional<int64_t>(id));
  // Robot 1 comes back; robot 0 never does.
  for (int k = 0; k < 29; ++k) {
    clock.Advance(std::chrono::seconds(1));
    station.OnRobotState(RobotState(1, "exploring", 10.0 + k));
    station.Tick();
  }
  EXPECT_EQ(station.live_mission(), std::optional<int64_t>(id)) << "still waiting";
  station.OnRobotState(RobotState(1, "done", 40.0));
  clock.Advance(std::chrono::seconds(2));
  station.Tick();
  EXPECT_EQ(station.live_mission(), std::nullopt);
  const Result<MissionInfo> info = station.Mission(id);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->state, MissionState::kFinished);
  EXPECT_EQ(info->end, MissionEnd::kAllFinished);
  bool lost = false;
  for (const EventRow& e : Alerts(station, id)) {
    lost = lost ||
           (e.robot == 0 && e.message.find("since the station restarted") != std::string::npos);
  }
  EXPECT_TRUE(lost);
  station.OnRobotState(RobotState(1, "idle", 41.0));
  EXPECT_TRUE(station.StartMission(Request(), "session 2").ok()) << "no 409 forever";
  std::filesystem::remove_all(dir);
}

// "No long work under the lock that requests wait on": request latency
// (Fleet, Mission, SubscriptionFor from another thread) while keyframes
// stream in, the ticks compute coverage and frontiers, and the pose graph's
// worker recomputes and swaps in the map. Figures in docs/benchmarks.md.
TEST(StationGuardTest, RequestsDoNotWaitBehindTheMapsWork) {
  ManualClock clock{T(1.77e9)};
  GroundStation station(NewMemoryMissionStore(), NoCommands, &clock);
  station.OnRobotState(RobotState(0, "idle", 1.0));
  Result<MissionInfo> started = station.StartMission(Request(), "session 1");
  ASSERT_TRUE(started.ok());
  std::atomic<bool> done{false};
  std::vector<double> latencies;
  std::thread client([&] {
    while (!done.load()) {
      const auto t0 = std::chrono::steady_clock::now();
      (void)station.Fleet();
      (void)station.Mission(started->id);
      (void)station.SubscriptionFor(started->id, ~uint64_t{0} >> 1);
      latencies.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  // A 60 m x 60 m map: rooms on a grid, one keyframe each, ticks between.
  const auto t0 = std::chrono::steady_clock::now();
  uint32_t seq = 0;
  for (int j = 0; j < 10; ++j) {
    for (int i = 0; i < 10; ++i, ++seq) {
      const Pose2 at(2.0 + 6.0 * i, 1.5 + 6.0 * j, 0.0);
      station.OnRobotState(RobotState(0, "exploring", 2.0 + seq));
      station.OnKeyframe(0, BoxKeyframe(seq, 2.0 + seq, at, Pose2(2.0, 1.5, 0.0)));
      clock.Advance(std::chrono::milliseconds(100));
      station.Tick();
    }
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  done = true;
  client.join();
  ASSERT_FALSE(latencies.empty());
  std::sort(latencies.begin(), latencies.end());
  const double p50 = latencies[latencies.size() / 2];
  const double p99 = latencies[latencies.size() * 99 / 100];
  const double worst = latencies.back();
  std::printf("requests %zu: p50 %.2f ms, p99 %.2f ms, max %.2f ms (100 keyframes, %.2f s)\n",
              latencies.size(), 1e3 * p50, 1e3 * p99, 1e3 * worst, total);
  // What it catches is seconds (the 15 s under the lock). With the
  // frontier search and the coverage areas under the lock: p99 0.97 s on the
  // loaded 2-core VM; on a snapshot outside it (harden3): p99 23-142 ms, max
  // 54-196 ms at load 22-25 (docs/benchmarks.md). The bound leaves room for a
  // loaded machine's scheduling, not for a whole-grid scan per tick.
  EXPECT_LT(worst, 5.0);
  EXPECT_LT(p99, 0.5);
  EXPECT_LT(p50, 0.05);
}

}  // namespace
}  // namespace cartomatic::gcs
