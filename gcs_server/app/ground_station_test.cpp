#include "gcs_server/app/ground_station.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "gcs_server/fleet/tile_frame.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

// Records what would go to browsers.
class RecordingSink : public LiveOutput {
 public:
  void PublishFleet(std::string text) override { fleet.push_back(json::parse(text)); }
  void PublishText(std::string text) override { texts.push_back(json::parse(text)); }
  void PublishTiles(int64_t mission, std::string frame) override {
    tile_missions.push_back(mission);
    frames.push_back(std::move(frame));
  }
  int Count(const std::string& type) const {
    int n = 0;
    for (const json& t : texts) n += t["type"] == type ? 1 : 0;
    return n;
  }
  std::vector<json> fleet, texts;
  std::vector<int64_t> tile_missions;
  std::vector<std::string> frames;
};

LaserScan BoxScan(const Pose2& pose, double w, double h) {
  LaserScan scan;
  scan.angle_min = -M_PI;
  scan.angle_increment = 2 * M_PI / 360;
  scan.range_min = 0.1;
  scan.range_max = 30;
  for (int k = 0; k < 360; ++k) {
    const double a = pose.theta() + scan.BeamAngle(k);
    const double dx = std::cos(a), dy = std::sin(a);
    double best = 1e9;
    if (dx > 1e-9) best = std::min(best, (w - pose.x()) / dx);
    if (dx < -1e-9) best = std::min(best, -pose.x() / dx);
    if (dy > 1e-9) best = std::min(best, (h - pose.y()) / dy);
    if (dy < -1e-9) best = std::min(best, -pose.y() / dy);
    scan.ranges.push_back(static_cast<float>(best));
  }
  return scan;
}

StartMissionRequest Request(std::optional<int> robots, double time_limit_s) {
  StartMissionRequest r;
  r.robots = robots;
  r.time_limit_s = time_limit_s;
  return r;
}

RobotSnapshot State(int id, const std::string& mode, double t, double x = 1.0) {
  RobotSnapshot s;
  s.id = id;
  s.mode = RobotModeFromName(mode).value();
  s.t = t;
  s.pose = Pose2(x, 1.0, 0.0);
  return s;
}

class GroundStationTest : public ::testing::Test {
 protected:
  GroundStationTest()
      : station_(
            NewMemoryMissionStore(),
            [this](const OutgoingCommand& c) {
              commands_.push_back(c);
              return Status::Ok();
            },
            &clock_) {
    station_.SetLiveSink(&sink_);
  }
  void Advance(double s) { clock_.Set(clock_.Now() + FromSeconds(s)); }

  ManualClock clock_;
  std::vector<OutgoingCommand> commands_;
  RecordingSink sink_;
  GroundStation station_;
};

TEST_F(GroundStationTest, StartBuildsTheGlobalMapAndEndsWhenAllAreDone) {
  station_.OnRobotState(State(0, "idle", 1.0));
  station_.OnRobotState(State(1, "idle", 1.0));
  EXPECT_EQ(station_.StartMission(Request(1, 1800), "session 1").status().code(), StatusCode::kOk);
  ASSERT_EQ(commands_.size(), 1u);  // Only robot 0: one addressed start.
  EXPECT_EQ(commands_[0].robot, 0);
  EXPECT_EQ(commands_[0].kind, OutgoingCommand::Kind::kStart);
  EXPECT_EQ(station_.StartMission(Request(std::nullopt, 1800), "session 1").status().code(),
            StatusCode::kFailedPrecondition);
  const int64_t id = *station_.live_mission();

  station_.OnRobotState(State(0, "exploring", 2.0));
  station_.OnKeyframe(0, 0, 2.0, Pose2(2, 1.5, 0), BoxScan(Pose2(2, 1.5, 0), 6, 4));
  station_.OnKeyframe(0, 1, 3.0, Pose2(4, 2.5, 1), BoxScan(Pose2(4, 2.5, 1), 6, 4));
  station_.Tick();
  ASSERT_FALSE(sink_.frames.empty());
  EXPECT_EQ(sink_.tile_missions.back(), id);
  Result<DecodedTileFrame> frame = DecodeTileFrame(sink_.frames.back());
  ASSERT_TRUE(frame.ok());
  EXPECT_FALSE(frame->tiles.empty());
  ASSERT_FALSE(sink_.fleet.empty());
  EXPECT_EQ(sink_.fleet.back()["mission"]["id"], id);
  EXPECT_EQ(sink_.fleet.back()["robots"].size(), 2u);
  EXPECT_GT(sink_.fleet.back()["mission"]["explored_m2"].get<double>(), 15.0);
  EXPECT_GE(sink_.Count("coverage"), 1);

  // A reconnecting client that holds every version gets no tiles.
  Result<LiveSnapshot> snapshot = station_.Subscribe(std::nullopt, 0);
  ASSERT_TRUE(snapshot.ok());
  EXPECT_FALSE(snapshot->tile_frames.empty());
  const uint64_t newest = frame->tiles.back().tile.version;
  EXPECT_TRUE(station_.Subscribe(id, newest)->tile_frames.empty());

  // Robot 1 is not in the mission: robot 0 done ends it.
  station_.OnRobotState(State(0, "done", 50.0));
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
  Result<json> mission = station_.Mission(id);
  ASSERT_TRUE(mission.ok());
  EXPECT_EQ((*mission)["state"], "finished");
  EXPECT_EQ((*mission)["end_reason"], "all_finished");

  // Downloads after the run come from the store.
  Result<Download> pgm = station_.GetDownload(id, "map.pgm");
  ASSERT_TRUE(pgm.ok()) << pgm.status().ToString();
  EXPECT_EQ(pgm->body.substr(0, 2), "P5");
  Result<Download> zip = station_.GetDownload(id, "bundle.zip");
  ASSERT_TRUE(zip.ok());
  EXPECT_EQ(zip->body.substr(0, 2), "PK");
  EXPECT_EQ(station_.GetDownload(id, "passwd").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(station_.GetDownload(id + 5, "map.pgm").status().code(), StatusCode::kNotFound);
  Result<std::string> tiles = station_.Tiles(id, std::nullopt);
  ASSERT_TRUE(tiles.ok());
  EXPECT_GE(DecodeTileFrame(*tiles)->tiles.size(), frame->tiles.size());
  // Replay before the first keyframe: no tiles.
  EXPECT_TRUE(DecodeTileFrame(*station_.Tiles(id, 1.0))->tiles.empty());
}

TEST_F(GroundStationTest, AbortStopAndAlertsAreEventsWithWho) {
  EXPECT_EQ(station_.StartMission(Request(std::nullopt, 1800), "s").status().code(),
            StatusCode::kUnavailable);
  station_.OnRobotState(State(0, "idle", 1.0));
  station_.OnRobotState(State(1, "idle", 1.0));
  ASSERT_TRUE(station_.StartMission(Request(std::nullopt, 600), "session 7").ok());
  ASSERT_EQ(commands_.size(), 1u);
  EXPECT_EQ(commands_[0].robot, -1);  // Everyone: one broadcast start.
  EXPECT_DOUBLE_EQ(commands_[0].time_limit_s, 600);
  const int64_t id = *station_.live_mission();
  EXPECT_EQ(station_.StopRobot(9, "session 7").code(), StatusCode::kNotFound);
  EXPECT_TRUE(station_.StopRobot(1, "session 7").ok());
  EXPECT_EQ(commands_.back().kind, OutgoingCommand::Kind::kStopRobot);
  EXPECT_EQ(commands_.back().robot, 1);

  station_.OnRobotLost(1, "liveliness lost");
  Advance(5.0);
  station_.Tick();  // Robot 0 silent now.
  Result<json> aborted = station_.AbortMission(id, "session 7");
  ASSERT_TRUE(aborted.ok());
  EXPECT_EQ((*aborted)["state"], "aborted");
  EXPECT_EQ(commands_.back().kind, OutgoingCommand::Kind::kAbort);
  EXPECT_EQ(station_.AbortMission(id, "session 7").status().code(),
            StatusCode::kFailedPrecondition);

  Result<Download> events = station_.GetDownload(id, "events.json");
  ASSERT_TRUE(events.ok());
  const json list = json::parse(events->body)["events"];
  int commands = 0, alerts = 0;
  for (const json& e : list) {
    if (e["kind"] == "command") {
      ++commands;
      EXPECT_EQ(e["who"], "session 7");
    }
    alerts += e["kind"] == "alert" ? 1 : 0;
  }
  EXPECT_EQ(commands, 3);  // Start, stop robot 1, abort.
  EXPECT_GE(alerts, 2);    // Robot 1 lost, robot 0 silent.
}

TEST_F(GroundStationTest, TimeLimitEndsTheMissionAndAbortsTheRobots) {
  station_.OnRobotState(State(0, "idle", 10.0));
  ASSERT_TRUE(station_.StartMission(Request(std::nullopt, 60), "s").ok());
  station_.OnRobotState(State(0, "exploring", 69.0));
  station_.Tick();
  EXPECT_TRUE(station_.live_mission());
  station_.OnRobotState(State(0, "returning", 70.5));
  station_.Tick();
  EXPECT_FALSE(station_.live_mission());
  EXPECT_EQ(commands_.back().kind, OutgoingCommand::Kind::kAbort);
  EXPECT_EQ(station_.Missions()["missions"][0]["end_reason"], "time_limit");
}

// A station killed mid-mission (SIGKILL, after its store committed) and
// started again on the same SQLite file resumes the live mission: the mission
// is still running, its map is rebuilt from the committed keyframes, and new
// tile versions continue above the stored ones.
TEST(GroundStationRestartTest, KilledMidMissionResumesFromTheStore) {
  const std::string dir = ::testing::TempDir() + "gcs_restart_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = dir + "/missions.db";
  auto no_commands = [](const OutgoingCommand&) { return Status::Ok(); };

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The doomed server: a mission with 6 keyframes, committed, then 2 more
    // that may or may not make it, then SIGKILL with no clean shutdown.
    ManualClock clock;
    Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(db);
    if (!store.ok()) _exit(3);
    auto* station = new GroundStation(std::move(store).value(), no_commands, &clock);
    station->OnRobotState(State(0, "idle", 1.0));
    if (!station->StartMission(Request(std::nullopt, 1800), "session 1").ok()) _exit(4);
    station->OnRobotState(State(0, "exploring", 2.0));
    for (uint32_t k = 0; k < 6; ++k) {
      const Pose2 pose(1.0 + 0.6 * k, 1.5, 0.2 * k);
      station->OnKeyframe(0, k, 2.0 + k, pose, BoxScan(pose, 6, 4));
      station->Tick();
    }
    if (!station->FlushStore().ok()) _exit(5);
    for (uint32_t k = 6; k < 8; ++k) {
      const Pose2 pose(4.0, 1.0 + 0.3 * k, 0.0);
      station->OnKeyframe(0, k, 2.0 + k, pose, BoxScan(pose, 6, 4));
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
  Result<std::vector<KeyframeRow>> keyframes = (*reopened)->Keyframes(1);
  ASSERT_TRUE(keyframes.ok());
  EXPECT_GE(keyframes->size(), 6u);  // Everything flushed before the kill.
  EXPECT_LE(keyframes->size(), 8u);
  Result<std::vector<TileRow>> tiles = (*reopened)->LatestTiles(1, "global");
  ASSERT_TRUE(tiles.ok());
  ASSERT_FALSE(tiles->empty());
  uint64_t stored_version = 0;
  for (const TileRow& t : *tiles) stored_version = std::max(stored_version, t.version);

  RecordingSink sink;
  GroundStation station(std::move(reopened).value(), no_commands, &clock);
  station.SetLiveSink(&sink);
  ASSERT_TRUE(station.Resume().ok());
  ASSERT_EQ(station.live_mission(), std::optional<int64_t>(1));
  EXPECT_EQ((*station.Mission(1))["state"], "running");
  // The rebuilt map is served at once, and it is the committed one.
  Result<LiveSnapshot> snapshot = station.Subscribe(std::nullopt, 0);
  ASSERT_TRUE(snapshot.ok());
  EXPECT_FALSE(snapshot->tile_frames.empty());
  Result<Download> pgm = station.GetDownload(1, "map.pgm");
  ASSERT_TRUE(pgm.ok()) << pgm.status().ToString();
  // New data continues the mission with versions above the stored ones.
  station.OnRobotState(State(0, "exploring", 20.0));
  const Pose2 pose(5.0, 3.0, 2.0);
  station.OnKeyframe(0, 8, 20.0, pose, BoxScan(pose, 6, 4));
  station.Tick();
  ASSERT_FALSE(sink.frames.empty());
  for (const std::string& frame : sink.frames) {
    const Result<DecodedTileFrame> decoded = DecodeTileFrame(frame);  // Outlives the loop.
    ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
    for (const mapping::VersionedTile& v : decoded->tiles)
      EXPECT_GT(v.tile.version, stored_version);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cartomatic::gcs
