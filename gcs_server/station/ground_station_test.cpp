#include "gcs_server/station/ground_station.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

#include "gcs_server/station/store_rows.h"
#include "gcs_server/station/testing/robot_state.h"
#include "gcs_server/station/testing/room_scan.h"
#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

Time T(double seconds) { return TimeFromSeconds(seconds); }

// Records what would go to browsers, as the typed values the station sends.
class RecordingSink : public LiveOutput {
 public:
  void PublishFleet(const FleetState& state) override { fleet.push_back(state); }
  void Publish(const LiveMessage& message) override { messages.push_back(message); }
  void PublishTiles(int64_t mission, const TileBatch& tiles) override {
    tile_missions.push_back(mission);
    batches.push_back(tiles);
  }
  template <typename T>
  std::vector<T> All() const {
    std::vector<T> out;
    for (const LiveMessage& m : messages) {
      if (const T* value = std::get_if<T>(&m)) out.push_back(*value);
    }
    return out;
  }
  std::vector<FleetState> fleet;
  std::vector<LiveMessage> messages;
  std::vector<int64_t> tile_missions;
  std::vector<TileBatch> batches;
};

Keyframe BoxKeyframe(uint32_t seq, double t, const Pose2& pose) {
  Keyframe k;
  k.seq = seq;
  k.stamp = T(t);
  k.pose = pose;
  k.scan = testing::RoomScan(pose, 6, 4);  // A 6 m x 4 m box.
  k.scan.stamp = k.stamp;
  return k;
}

StartMissionRequest Request(std::optional<int> robots, double time_limit_s) {
  StartMissionRequest r;
  r.robots = robots;
  r.time_limit = FromSeconds(time_limit_s);
  return r;
}

using testing::RobotState;

class GroundStationTest : public ::testing::Test {
 protected:
  GroundStationTest()
      : station_(
            NewMemoryMissionStore(),
            [this](const MissionCommand& c) {
              commands_.push_back(c);
              return Status::Ok();
            },
            &clock_) {
    station_.SetLiveSink(&sink_);
  }
  void Advance(double s) { clock_.Advance(FromSeconds(s)); }

  // The station clock is Unix-epoch wall time: start in 2026.
  ManualClock clock_{T(1.77e9)};
  std::vector<MissionCommand> commands_;
  RecordingSink sink_;
  GroundStation station_;
};

TEST_F(GroundStationTest, StartBuildsTheGlobalMapAndEndsWhenAllAreDone) {
  station_.OnRobotState(RobotState(0, "idle", 1.0));
  station_.OnRobotState(RobotState(1, "idle", 1.0));
  ASSERT_TRUE(station_.StartMission(Request(1, 1800), "session 1").ok());
  ASSERT_EQ(commands_.size(), 1u);  // Only robot 0: one addressed start.
  EXPECT_EQ(commands_[0].robot, 0);
  EXPECT_EQ(commands_[0].kind, MissionCommandKind::kStart);
  EXPECT_EQ(commands_[0].time_limit, std::chrono::seconds(1800));
  EXPECT_EQ(station_.StartMission(Request(std::nullopt, 1800), "session 1").status().code(),
            StatusCode::kFailedPrecondition);
  const int64_t id = *station_.live_mission();

  station_.OnRobotState(RobotState(0, "exploring", 2.0));
  station_.OnKeyframe(0, BoxKeyframe(0, 2.0, Pose2(2, 1.5, 0)));
  station_.OnKeyframe(0, BoxKeyframe(1, 3.0, Pose2(4, 2.5, 1)));
  station_.Tick();
  ASSERT_FALSE(sink_.batches.empty());
  EXPECT_EQ(sink_.tile_missions.back(), id);
  const TileBatch& batch = sink_.batches.back();
  ASSERT_FALSE(batch.empty());
  EXPECT_LE(batch.size(), kMaxTilesPerBatch);
  ASSERT_FALSE(sink_.fleet.empty());
  const FleetState& fleet = sink_.fleet.back();
  ASSERT_TRUE(fleet.mission);
  EXPECT_EQ(fleet.mission->id, id);
  EXPECT_EQ(fleet.mission->elapsed, std::chrono::seconds(2));  // Started at t = 1 s, now 3 s.
  EXPECT_EQ(fleet.robots.size(), 2u);
  EXPECT_EQ(fleet.t, T(3.0));
  EXPECT_GT(fleet.mission->explored_m2, 15.0);  // Most of the 6 m x 4 m box.
  const std::vector<CoverageRow> coverage = sink_.All<CoverageRow>();
  ASSERT_GE(coverage.size(), 1u);
  EXPECT_DOUBLE_EQ(coverage.back().elapsed_s, 2.0);
  EXPECT_FALSE(sink_.All<FrontierUpdate>().empty());

  // A reconnecting client that holds every version gets no tiles.
  Result<SubscriptionState> subscription = station_.SubscriptionFor(std::nullopt, 0);
  ASSERT_TRUE(subscription.ok());
  ASSERT_TRUE(subscription->mission);
  EXPECT_EQ(subscription->mission->id, id);
  EXPECT_FALSE(subscription->tiles.empty());
  const uint64_t newest = batch.back().tile.version;
  EXPECT_TRUE(station_.SubscriptionFor(id, newest)->tiles.empty());

  // The map as it is at the end, to compare with the stored one after it.
  Result<Grid2D<uint8_t>> live_map = station_.MissionMap(id);
  ASSERT_TRUE(live_map.ok());

  // Robot 1 is not in the mission: robot 0 done ends it.
  station_.OnRobotState(RobotState(0, "done", 50.0));
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
  Result<MissionInfo> mission = station_.Mission(id);
  ASSERT_TRUE(mission.ok());
  EXPECT_EQ(mission->state, MissionState::kFinished);
  EXPECT_EQ(mission->end, MissionEnd::kAllFinished);
  EXPECT_EQ(mission->ended, T(50.0));
  EXPECT_EQ(mission->elapsed, std::chrono::seconds(49));
  const std::vector<MissionInfo> changes = sink_.All<MissionInfo>();
  ASSERT_EQ(changes.size(), 2u);  // Started, finished.
  EXPECT_EQ(changes.back().state, MissionState::kFinished);

  // After the run the map is the mosaic of the stored tiles: the same cells
  // (tiles that never left unknown are not stored, so outside it is unknown).
  Result<Grid2D<uint8_t>> stored_map = station_.MissionMap(id);
  ASSERT_TRUE(stored_map.ok()) << stored_map.status().ToString();
  int known = 0;
  for (int j = 0; j < live_map->limits().height(); ++j) {
    for (int i = 0; i < live_map->limits().width(); ++i) {
      const Eigen::Vector2d p = live_map->limits().CellCenter(CellIndex(i, j));
      const uint8_t stored = stored_map->ValueOr(stored_map->limits().WorldToCell(p), kUnknownCell);
      ASSERT_EQ(stored, live_map->at(i, j)) << "cell " << i << ", " << j;
      known += stored != kUnknownCell ? 1 : 0;
    }
  }
  EXPECT_GT(known, 15.0 / (0.05 * 0.05));  // The explored box, in 5 cm cells.

  Result<std::vector<mapping::VersionedTile>> tiles = station_.Tiles(id, std::nullopt);
  ASSERT_TRUE(tiles.ok());
  EXPECT_GE(tiles->size(), batch.size());
  // Replay before the first keyframe: no tiles.
  EXPECT_TRUE(station_.Tiles(id, T(1.0))->empty());
  EXPECT_EQ(station_.Tiles(id + 5, std::nullopt).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(station_.MissionMap(id + 5).status().code(), StatusCode::kNotFound);
}

TEST_F(GroundStationTest, AsksForMissingKeyframesAndTakesThemOnceEvenAfterTheEnd) {
  std::vector<KeyframeRequest> requests;
  station_.SetRequestSink([&](const KeyframeRequest& r) {
    requests.push_back(r);
    return Status::Ok();
  });
  station_.OnRobotState(RobotState(0, "idle", 1.0));
  station_.OnRobotState(RobotState(1, "idle", 1.0));
  station_.OnKeyframe(0, BoxKeyframe(0, 1.0, Pose2(2, 1.5, 0)));  // Before the start: kept.
  ASSERT_TRUE(station_.StartMission(Request(std::nullopt, 1800), "session 1").ok());
  const int64_t id = *station_.live_mission();
  RobotStatus s0 = RobotState(0, "exploring", 2.0);
  s0.keyframes_recorded = 4;  // Seqs 1..3 were lost on the way.
  station_.OnRobotState(s0);
  RobotStatus s1 = RobotState(1, "exploring", 2.0);
  s1.keyframes_recorded = 0;
  station_.OnRobotState(s1);
  station_.Tick();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].robot, 0);
  ASSERT_EQ(requests[0].ranges.size(), 1u);
  EXPECT_EQ(requests[0].ranges[0], (SeqRange{1, 3}));
  station_.Tick();
  EXPECT_EQ(requests.size(), 1u);  // Rate-limited: not again within the period.

  station_.OnKeyframe(0, BoxKeyframe(1, 3.0, Pose2(3, 2.0, 0.5)));
  station_.OnKeyframe(0, BoxKeyframe(1, 3.0, Pose2(3, 2.0, 0.5)));  // A duplicate.
  Result<MissionInfo> mission = station_.Mission(id);
  station_.Tick();
  mission = station_.Mission(id);
  ASSERT_TRUE(mission.ok());
  ASSERT_EQ(mission->keyframes.size(), 2u);
  EXPECT_EQ(mission->keyframes[0].recorded, 4u);
  EXPECT_EQ(mission->keyframes[0].stored, 2u);
  EXPECT_EQ(mission->keyframes[0].missing, 2u);
  EXPECT_EQ(mission->map_keyframes, 2);
  EXPECT_FALSE(mission->final_map);  // Running.

  // The mission ends with two keyframes still missing; they come afterwards.
  station_.OnRobotState(RobotState(0, "done", 50.0));
  station_.OnRobotState(RobotState(1, "done", 50.0));
  station_.Tick();
  ASSERT_FALSE(station_.live_mission());
  EXPECT_FALSE(station_.Mission(id)->final_map);  // Ended, but keyframes are missing.
  Advance(3.0);
  station_.Tick();  // Still asked for after the end.
  ASSERT_EQ(requests.size(), 2u);
  EXPECT_EQ(requests[1].ranges[0], (SeqRange{2, 2}));
  const size_t batches_at_end = sink_.batches.size();
  station_.OnKeyframe(0, BoxKeyframe(2, 4.0, Pose2(4, 2.5, 1.0)));
  station_.OnKeyframe(0, BoxKeyframe(3, 5.0, Pose2(4.5, 2.5, 1.5)));
  station_.Tick();
  // What they changed reaches the live views, not only the store.
  ASSERT_GT(sink_.batches.size(), batches_at_end);
  EXPECT_EQ(sink_.tile_missions.back(), id);
  mission = station_.Mission(id);
  ASSERT_TRUE(mission.ok());
  EXPECT_EQ(mission->state, MissionState::kFinished);
  EXPECT_EQ(mission->keyframes[0].stored, 4u);
  EXPECT_EQ(mission->keyframes[0].missing, 0u);
  EXPECT_EQ(mission->map_keyframes, 4);
  // The final map is complete once the graph's final optimisation with the
  // late keyframes is applied (its worker thread: waited for, bounded).
  for (int k = 0; k < 300 && !station_.Mission(id)->final_map; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    station_.Tick();
  }
  mission = station_.Mission(id);
  EXPECT_TRUE(mission->final_map);
  ASSERT_TRUE(mission->optimization);
  EXPECT_TRUE(mission->optimization->final);
  EXPECT_EQ(mission->optimization->keyframes, 4);
  Advance(3.0);
  station_.Tick();
  EXPECT_EQ(requests.size(), 2u);  // Nothing missing: nothing asked.
  // The late keyframes are in the stored final map.
  EXPECT_TRUE(station_.MissionMap(id).ok());
}

TEST_F(GroundStationTest, AbortStopAndAlertsAreEventsWithWho) {
  EXPECT_EQ(station_.StartMission(Request(std::nullopt, 1800), "s").status().code(),
            StatusCode::kUnavailable);
  station_.OnRobotState(RobotState(0, "idle", 1.0));
  station_.OnRobotState(RobotState(1, "idle", 1.0));
  ASSERT_TRUE(station_.StartMission(Request(std::nullopt, 600), "session 7").ok());
  ASSERT_EQ(commands_.size(), 1u);
  EXPECT_EQ(commands_[0].robot, kAllRobots);  // Everyone: one broadcast start.
  EXPECT_EQ(commands_[0].time_limit, std::chrono::seconds(600));
  const int64_t id = *station_.live_mission();
  EXPECT_EQ(station_.StopRobot(9, "session 7").code(), StatusCode::kNotFound);
  EXPECT_TRUE(station_.StopRobot(1, "session 7").ok());
  EXPECT_EQ(commands_.back().kind, MissionCommandKind::kStopRobot);
  EXPECT_EQ(commands_.back().robot, 1);

  station_.OnRobotLost(1, "liveliness lost");
  Advance(5.0);
  station_.Tick();  // Robot 0 silent now.
  Result<MissionInfo> aborted = station_.AbortMission(id, "session 7");
  ASSERT_TRUE(aborted.ok());
  EXPECT_EQ(aborted->state, MissionState::kAborted);
  EXPECT_EQ(aborted->end, MissionEnd::kAborted);
  EXPECT_EQ(commands_.back().kind, MissionCommandKind::kAbort);
  EXPECT_EQ(station_.AbortMission(id, "session 7").status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(station_.AbortMission(id + 1, "session 7").status().code(), StatusCode::kNotFound);

  Result<std::vector<EventRow>> events = station_.Events(id);
  ASSERT_TRUE(events.ok());
  int commands = 0, alerts = 0;
  for (const EventRow& e : *events) {
    if (e.kind == "command") {
      ++commands;
      EXPECT_EQ(e.who, "session 7");
    }
    alerts += e.kind == "alert" ? 1 : 0;
  }
  EXPECT_EQ(commands, 3);  // Start, stop robot 1, abort.
  EXPECT_GE(alerts, 2);    // Robot 1 lost, robot 0 silent.
  // What went live is what was stored, in the same order.
  std::vector<int64_t> live_ids;
  for (const EventRow& e : sink_.All<EventRow>()) {
    if (e.mission == id) live_ids.push_back(e.id);
  }
  std::vector<int64_t> stored_ids;
  for (const EventRow& e : *events) stored_ids.push_back(e.id);
  EXPECT_EQ(live_ids, stored_ids);
}

TEST_F(GroundStationTest, TimeLimitEndsTheMissionAndAbortsTheRobots) {
  station_.OnRobotState(RobotState(0, "idle", 10.0));
  ASSERT_TRUE(station_.StartMission(Request(std::nullopt, 60), "s").ok());
  station_.OnRobotState(RobotState(0, "exploring", 69.0));
  station_.Tick();
  EXPECT_TRUE(station_.live_mission());
  station_.OnRobotState(RobotState(0, "returning", 70.5));
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
  EXPECT_EQ(commands_.back().kind, MissionCommandKind::kAbort);
  Result<std::vector<MissionInfo>> missions = station_.Missions();
  ASSERT_TRUE(missions.ok());
  ASSERT_EQ(missions->size(), 1u);
  EXPECT_EQ(missions->front().end, MissionEnd::kTimeLimit);
  EXPECT_EQ(missions->front().state, MissionState::kFinished);
}

// Every wall time the station hands out comes from the one injected clock:
// fleet state, liveliness, event times, the mission's creation.
TEST_F(GroundStationTest, WallTimesComeFromTheInjectedClock) {
  station_.OnRobotState(RobotState(0, "idle", 1.0));
  Advance(0.25);
  const FleetState fleet = station_.Fleet();
  EXPECT_EQ(fleet.wall, clock_.Now());
  ASSERT_EQ(fleet.robots.size(), 1u);
  EXPECT_EQ(fleet.robots[0].since_seen, std::chrono::milliseconds(250));
  const Time started_at = clock_.Now();
  Result<MissionInfo> mission = station_.StartMission(Request(std::nullopt, 60), "s");
  ASSERT_TRUE(mission.ok());
  EXPECT_EQ(mission->created, started_at);
  Advance(2.0);
  ASSERT_TRUE(station_.AbortMission(mission->id, "s").ok());
  Result<std::vector<EventRow>> events = station_.Events(mission->id);
  ASSERT_TRUE(events.ok());
  ASSERT_FALSE(events->empty());
  EXPECT_EQ(events->front().wall_ms, UnixMillis(started_at));
  EXPECT_EQ(events->back().wall_ms, UnixMillis(clock_.Now()));
}

// A client subscribing to a past mission gets its stored tiles, in batches.
TEST_F(GroundStationTest, SubscriptionToAPastMissionReadsTheStore) {
  station_.OnRobotState(RobotState(0, "idle", 1.0));
  ASSERT_TRUE(station_.StartMission(Request(std::nullopt, 60), "s").ok());
  const int64_t id = *station_.live_mission();
  station_.OnKeyframe(0, BoxKeyframe(0, 2.0, Pose2(2, 1.5, 0)));
  station_.Tick();
  Result<std::vector<mapping::VersionedTile>> live_tiles = station_.Tiles(id, std::nullopt);
  ASSERT_TRUE(live_tiles.ok());
  ASSERT_TRUE(station_.AbortMission(id, "s").ok());

  Result<SubscriptionState> all = station_.SubscriptionFor(std::nullopt, 0);
  ASSERT_TRUE(all.ok());
  ASSERT_TRUE(all->mission);
  EXPECT_EQ(all->mission->id, id);
  EXPECT_EQ(all->mission->state, MissionState::kAborted);
  size_t count = 0;
  uint64_t previous = 0;
  for (const TileBatch& b : all->tiles) {
    EXPECT_LE(b.size(), kMaxTilesPerBatch);
    for (const mapping::VersionedTile& v : b) {
      EXPECT_GT(v.tile.version, previous) << "in version order";
      previous = v.tile.version;
      ++count;
    }
  }
  EXPECT_EQ(count, live_tiles->size());
  EXPECT_EQ(station_.SubscriptionFor(id + 1, 0).status().code(), StatusCode::kNotFound);
}

// A store whose reads of keyframes and tiles wait at a gate, to show what the
// station does while one of them is slow (a big mission on a busy disk).
class GatedStore final : public MissionStore {
 public:
  explicit GatedStore(std::unique_ptr<MissionStore> inner) : inner_(std::move(inner)) {}
  void Close() {
    std::lock_guard<std::mutex> lock(mu_);
    open_ = false;
  }
  void Open() {
    std::lock_guard<std::mutex> lock(mu_);
    open_ = true;
    cv_.notify_all();
  }
  // Waits until a read is held at the gate.
  void WaitForReader() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return waiting_ > 0; });
  }

  Result<int64_t> CreateMission(const MissionRow& m) override { return inner_->CreateMission(m); }
  Status UpdateMission(const MissionRow& m) override { return inner_->UpdateMission(m); }
  void AppendKeyframe(KeyframeRow row) override { inner_->AppendKeyframe(std::move(row)); }
  void AppendTile(TileRow row) override { inner_->AppendTile(std::move(row)); }
  void AppendPose(PoseRow row) override { inner_->AppendPose(std::move(row)); }
  void AppendCoverage(CoverageRow row) override { inner_->AppendCoverage(std::move(row)); }
  void AppendRgbdKeyframe(RgbdKeyframeRow row) override {
    inner_->AppendRgbdKeyframe(std::move(row));
  }
  int64_t AppendEvent(EventRow row) override { return inner_->AppendEvent(std::move(row)); }
  Status Flush() override { return inner_->Flush(); }
  Result<std::vector<MissionRow>> ListMissions() const override { return inner_->ListMissions(); }
  Result<MissionRow> GetMission(int64_t id) const override { return inner_->GetMission(id); }
  Result<std::vector<TileRow>> LatestTiles(int64_t mission, std::string_view layer,
                                           std::optional<double> until) const override {
    Gate();
    return inner_->LatestTiles(mission, layer, until);
  }
  Result<std::vector<TileRow>> TilesSince(int64_t mission, std::string_view layer,
                                          uint64_t since) const override {
    Gate();
    return inner_->TilesSince(mission, layer, since);
  }
  Result<std::vector<KeyframeRow>> Keyframes(int64_t mission,
                                             std::optional<int> robot) const override {
    Gate();
    return inner_->Keyframes(mission, robot);
  }
  Result<std::vector<EventRow>> Events(int64_t mission) const override {
    return inner_->Events(mission);
  }
  Result<std::vector<PoseRow>> Poses(int64_t mission) const override {
    return inner_->Poses(mission);
  }
  Result<std::vector<CoverageRow>> Coverage(int64_t mission) const override {
    return inner_->Coverage(mission);
  }
  Result<std::vector<RgbdKeyframeRow>> RgbdKeyframes(int64_t mission) const override {
    return inner_->RgbdKeyframes(mission);
  }
  StoreStats stats() const override { return inner_->stats(); }

 private:
  void Gate() const {
    std::unique_lock<std::mutex> lock(mu_);
    ++waiting_;
    cv_.notify_all();
    cv_.wait(lock, [&] { return open_; });
    --waiting_;
  }

  std::unique_ptr<MissionStore> inner_;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  bool open_ = true;
  mutable int waiting_ = 0;
};

// The rebuild of a resumed mission and the reads of a past mission wait on
// the store, never with the state lock held: meanwhile the station keeps
// taking samples and answering the fleet state.
TEST(GroundStationLockTest, SlowStoreReadsDoNotStopTheStation) {
  auto owned = std::make_unique<GatedStore>(NewMemoryMissionStore());
  GatedStore* store = owned.get();
  MissionRow running;
  running.robots = {0};
  running.started_t = 1.0;
  const int64_t resumed_id = *store->CreateMission(running);
  for (uint32_t k = 0; k < 3; ++k) {
    store->AppendKeyframe(
        RowOfKeyframe(resumed_id, 0, BoxKeyframe(k, 2.0 + k, Pose2(1.0 + k, 1.5, 0.0))));
  }
  ManualClock clock;
  GroundStation station(
      std::move(owned), [](const MissionCommand&) { return Status::Ok(); }, &clock);

  // Runs `work` while a reader waits at the gate, then opens it: true if the
  // work finished within seconds and said so (with the state lock held by the
  // reader, it would have waited for the gate).
  auto in_time = [&](std::function<bool()> work) {
    auto done = std::async(std::launch::async, std::move(work));
    const bool ready = done.wait_for(std::chrono::seconds(10)) == std::future_status::ready;
    store->Open();
    return ready && done.get();
  };

  store->Close();
  std::thread resume([&] { EXPECT_TRUE(station.Resume().ok()); });
  store->WaitForReader();  // The rebuild is reading the keyframes.
  EXPECT_TRUE(in_time([&] {
    station.OnRobotState(RobotState(0, "exploring", 5.0));
    return station.Fleet().robots.size() == 1 && !station.live_mission();  // Not swapped in yet.
  })) << "the rebuild held the state lock";
  resume.join();
  EXPECT_EQ(station.live_mission(), std::optional<int64_t>(resumed_id));
  ASSERT_TRUE(station.AbortMission(resumed_id, "s").ok());

  store->Close();
  std::thread past([&] { EXPECT_TRUE(station.SubscriptionFor(resumed_id, 0).ok()); });
  store->WaitForReader();  // The past mission's tiles are being read.
  EXPECT_TRUE(in_time([&] {
    station.OnRobotState(RobotState(0, "done", 6.0));
    return station.Fleet().robots.at(0).status.mode == RobotMode::kDone;
  })) << "a past mission's read held the state lock";
  past.join();
}

// A station killed mid-mission (SIGKILL, after its store committed) and
// started again on the same SQLite file resumes the live mission: the mission
// is still running, its map is rebuilt from the committed keyframes, and new
// tile versions continue above the stored ones. An older mission left running
// is closed as cut off by the restart.
TEST(GroundStationRestartTest, KilledMidMissionResumesFromTheStore) {
  const std::string dir = ::testing::TempDir() + "gcs_restart_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = dir + "/missions.db";
  auto no_commands = [](const MissionCommand&) { return Status::Ok(); };

  {
    // A mission from an earlier crash, still marked running.
    Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(db);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    MissionRow old;
    old.robots = {0};
    old.started_t = 0.5;
    ASSERT_TRUE((*store)->CreateMission(old).ok());
  }
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The doomed server: a mission with 6 keyframes, committed, then 2 more
    // that may or may not make it, then SIGKILL with no clean shutdown.
    ManualClock clock;
    Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(db);
    if (!store.ok()) _exit(3);
    auto* station = new GroundStation(std::move(store).value(), no_commands, &clock);
    station->OnRobotState(RobotState(0, "idle", 1.0));
    if (!station->StartMission(Request(std::nullopt, 1800), "session 1").ok()) _exit(4);
    station->OnRobotState(RobotState(0, "exploring", 2.0));
    for (uint32_t k = 0; k < 6; ++k) {
      station->OnKeyframe(0, BoxKeyframe(k, 2.0 + k, Pose2(1.0 + 0.6 * k, 1.5, 0.2 * k)));
      station->Tick();
    }
    if (!station->FlushStore().ok()) _exit(5);
    for (uint32_t k = 6; k < 8; ++k) {
      station->OnKeyframe(0, BoxKeyframe(k, 2.0 + k, Pose2(4.0, 1.0 + 0.3 * k, 0.0)));
    }
    raise(SIGKILL);
    _exit(6);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child exited " << status;

  ManualClock clock;
  Result<std::unique_ptr<MissionStore>> reopened = OpenSqliteMissionStore(db);
  ASSERT_TRUE(reopened.ok()) << reopened.status().ToString();
  Result<std::vector<KeyframeRow>> keyframes = (*reopened)->Keyframes(2);
  ASSERT_TRUE(keyframes.ok());
  EXPECT_GE(keyframes->size(), 6u);  // Everything flushed before the kill.
  EXPECT_LE(keyframes->size(), 8u);
  Result<std::vector<TileRow>> tiles = (*reopened)->LatestTiles(2, kGlobalLayer);
  ASSERT_TRUE(tiles.ok());
  ASSERT_FALSE(tiles->empty());
  uint64_t stored_version = 0;
  for (const TileRow& t : *tiles) stored_version = std::max(stored_version, t.version);

  RecordingSink sink;
  GroundStation station(std::move(reopened).value(), no_commands, &clock);
  station.SetLiveSink(&sink);
  ASSERT_TRUE(station.Resume().ok());
  ASSERT_EQ(station.live_mission(), std::optional<int64_t>(2));
  EXPECT_EQ(station.Mission(2)->state, MissionState::kRunning);
  EXPECT_GE(station.mission_now(), T(2.0 + 5));  // The newest committed keyframe.
  Result<MissionInfo> old = station.Mission(1);
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(old->state, MissionState::kAborted);
  EXPECT_EQ(old->end, MissionEnd::kServerRestart);
  // The rebuilt map is served at once, and it is the committed one.
  Result<SubscriptionState> subscription = station.SubscriptionFor(std::nullopt, 0);
  ASSERT_TRUE(subscription.ok());
  EXPECT_FALSE(subscription->tiles.empty());
  Result<Grid2D<uint8_t>> map = station.MissionMap(2);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  // New data continues the mission with versions above the stored ones.
  station.OnRobotState(RobotState(0, "exploring", 20.0));
  station.OnKeyframe(0, BoxKeyframe(8, 20.0, Pose2(5.0, 3.0, 2.0)));
  station.Tick();
  ASSERT_FALSE(sink.batches.empty());
  for (const TileBatch& batch : sink.batches) {
    for (const mapping::VersionedTile& v : batch) EXPECT_GT(v.tile.version, stored_version);
  }
  std::filesystem::remove_all(dir);
}

// A live output whose first message waits until Open(); each event is
// recorded as its Publish returns, so a delivery that overtakes another shows.
// on_event (optional) runs for each event before it is recorded.
class GatedSink : public LiveOutput {
 public:
  void PublishFleet(const FleetState&) override {}
  void PublishTiles(int64_t, const TileBatch&) override {}
  void Publish(const LiveMessage& message) override {
    const EventRow* event = std::get_if<EventRow>(&message);
    if (event == nullptr) return;
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (!held_) {
        held_ = true;
        cv_.notify_all();
        cv_.wait(lock, [this] { return open_; });
      }
    }
    if (on_event) on_event(*event);
    std::lock_guard<std::mutex> lock(mu_);
    done_.push_back(event->message);
  }
  void AwaitHeld() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return held_; });
  }
  void Open() {
    std::lock_guard<std::mutex> lock(mu_);
    open_ = true;
    cv_.notify_all();
  }
  std::vector<std::string> Done() {
    std::lock_guard<std::mutex> lock(mu_);
    return done_;
  }
  std::function<void(const EventRow&)> on_event;

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool held_ = false;
  bool open_ = false;
  std::vector<std::string> done_;
};

TEST(GroundStationDeliveryTest, OutboxesGoOutInTheOrderTheyWereBuilt) {
  ManualClock clock{T(1.77e9)};
  GroundStation station(
      NewMemoryMissionStore(), [](const MissionCommand&) { return Status::Ok(); }, &clock);
  GatedSink sink;
  station.SetLiveSink(&sink);
  std::thread first([&] { station.RecordSecurityEvent("first"); });
  sink.AwaitHeld();  // "first" is being delivered, and waits.
  std::thread second([&] { station.RecordSecurityEvent("second"); });
  // "second" is built (stored) while "first" is still on its way out.
  for (int i = 0; i < 1000; ++i) {
    Result<std::vector<EventRow>> stored = station.Events(0);
    ASSERT_TRUE(stored.ok()) << stored.status().ToString();
    if (stored->size() >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(station.Events(0)->size(), 2u);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(sink.Done().empty()) << "\"" << sink.Done().front() << "\" overtook \"first\"";
  sink.Open();
  first.join();
  second.join();  // Its call returned with its own outbox delivered.
  EXPECT_EQ(sink.Done(), (std::vector<std::string>{"security: first", "security: second"}));
}

TEST(GroundStationDeliveryTest, ASinkCallingTheStationBackIsDeliveredAfterItsMessage) {
  ManualClock clock{T(1.77e9)};
  GroundStation station(
      NewMemoryMissionStore(), [](const MissionCommand&) { return Status::Ok(); }, &clock);
  GatedSink sink;
  sink.Open();
  sink.on_event = [&](const EventRow& e) {
    if (e.message == "security: first") station.RecordSecurityEvent("from the sink");
  };
  station.SetLiveSink(&sink);
  station.RecordSecurityEvent("first");  // Neither deadlocks nor sends the call-back first.
  EXPECT_EQ(sink.Done(), (std::vector<std::string>{"security: first", "security: from the sink"}));
}

}  // namespace
}  // namespace cartomatic::gcs
