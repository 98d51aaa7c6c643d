// Issue 18 §7, a full disk under the store: the station on a SQLite store in
// a 4 MiB tmpfs the test mounts. Filled up mid-mission, the station raises an
// alert (its fleet state, an event to the dashboard), loses nothing committed,
// keeps serving, keeps the new rows in memory, and writes them all when space
// returns. Skipped, saying why, where mount is not allowed (not root).
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/testing/room_scan.h"
#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

Time T(double seconds) { return TimeFromSeconds(seconds); }

Status NoCommands(const MissionCommand&) { return Status::Ok(); }

class EventSink : public LiveOutput {
 public:
  void PublishFleet(const FleetState&) override {}
  void Publish(const LiveMessage& message) override {
    if (const auto* e = std::get_if<EventRow>(&message)) events.push_back(*e);
  }
  void PublishTiles(int64_t, const TileBatch&) override {}
  int Count(const std::string& text) const {
    int n = 0;
    for (const EventRow& e : events) n += e.message.find(text) != std::string::npos;
    return n;
  }
  std::vector<EventRow> events;
};

// A tmpfs of `size` at a fresh folder, unmounted (lazily) at the end.
class SmallFilesystem {
 public:
  explicit SmallFilesystem(const std::string& size) {
    dir_ = ::testing::TempDir() + "gcs_disk_full_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir_);
    const std::string options = "size=" + size + ",mode=0700";
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, options.c_str()) != 0) {
      error_ =
          std::string("mount -t tmpfs -o ") + options + " " + dir_ + ": " + std::strerror(errno);
    } else {
      mounted_ = true;
    }
  }
  ~SmallFilesystem() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::string error_;
  bool mounted_ = false;
};

// Writes `path` until the filesystem is full (ENOSPC); returns the bytes written.
size_t FillUp(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::vector<char> block(64 * 1024, 'x');
  size_t total = 0;
  for (;;) {
    const size_t n = std::fwrite(block.data(), 1, block.size(), f);
    total += n;
    if (n < block.size() || std::fflush(f) != 0) break;
  }
  std::fclose(f);
  return total;
}

class DiskFullTest : public ::testing::Test {
 protected:
  Keyframe KeyframeAt(uint32_t seq) {
    Keyframe k;
    k.seq = seq;
    k.stamp = T(2.0 + seq);
    // Along a 20 m corridor of rooms, so tiles change too.
    const Pose2 at(2.0 + (seq % 10) * 2.0, 1.5 + (seq / 10 % 4) * 2.0, 0.0);
    k.pose = at;
    k.scan = testing::RoomScan(at, 6, 4);
    k.scan.stamp = k.stamp;
    return k;
  }
  void Feed(GroundStation& station, uint32_t seq) {
    RobotStatus s;
    s.robot = 0;
    s.mode = RobotMode::kExploring;
    s.stamp = T(2.0 + seq);
    s.pose = Pose2(1.0, 1.0, 0.0);
    s.keyframes_recorded = seq + 1;
    station.OnRobotState(s);
    station.OnKeyframe(0, KeyframeAt(seq));
    clock_.Advance(std::chrono::milliseconds(200));
    station.Tick();
  }
  // Waits (wall time, generous cap) for the store's writer to reach a state.
  template <typename Pred>
  bool WaitFor(GroundStation& station, Pred pred) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      station.Tick();
      if (pred(station.Fleet())) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  ManualClock clock_{T(1.77e9)};
};

TEST_F(DiskFullTest, AlertsKeepsServingLosesNothingAndRecovers) {
  SmallFilesystem fs("4m");
  if (!fs.mounted()) GTEST_SKIP() << "full-disk test skipped: " << fs.error();
  const std::string db = fs.dir() + "/missions.db";
  SqliteStoreOptions store_options;
  store_options.batch_window = std::chrono::milliseconds(20);
  store_options.retry_interval = std::chrono::milliseconds(50);
  Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(db, store_options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  GroundStationOptions options;
  options.optimize_map = false;
  EventSink sink;
  int64_t id = 0;
  size_t committed_before = 0;
  uint32_t seq = 0;
  {
    GroundStation station(std::move(store).value(), NoCommands, &clock_, options);
    station.SetLiveSink(&sink);
    RobotStatus idle;
    idle.robot = 0;
    idle.stamp = T(1.0);
    station.OnRobotState(idle);
    StartMissionRequest request;
    request.time_limit = std::chrono::seconds(1800);
    Result<MissionInfo> started = station.StartMission(request, "session 1");
    ASSERT_TRUE(started.ok()) << started.status().ToString();
    id = started->id;
    for (; seq < 20; ++seq) Feed(station, seq);
    ASSERT_TRUE(station.FlushStore().ok());
    committed_before = station.StoredKeyframes(id)->size();
    ASSERT_EQ(committed_before, 20u);
    ASSERT_TRUE(station.Fleet().store.writable);

    // The disk fills up (another program's file); the mission goes on.
    const std::string filler = fs.dir() + "/filler";
    const size_t filled = FillUp(filler);
    std::printf("filler: %zu bytes\n", filled);
    ASSERT_GT(filled, 0u);
    bool blocked = false;
    for (int k = 0; k < 400 && !blocked; ++k, ++seq) {
      Feed(station, seq);
      if (k % 10 == 9) {
        (void)station.FlushStore();  // Answers at once when blocked.
        blocked = !station.Fleet().store.writable;
      }
    }
    ASSERT_TRUE(blocked || WaitFor(station, [](const FleetState& f) { return !f.store.writable; }))
        << "the store never reported the full disk";
    const FleetState full = station.Fleet();
    EXPECT_EQ(full.store.reason, "database or disk is full");
    EXPECT_TRUE(full.store.blocked_since.has_value());
    EXPECT_GT(full.store.waiting, 0u);
    EXPECT_EQ(sink.Count("store: the mission database cannot be written (database or disk is "
                         "full)"),
              1);
    const Status flush = station.FlushStore();
    EXPECT_EQ(flush.code(), StatusCode::kUnavailable) << flush.ToString();

    // Keeps serving: the committed rows and the live mission are readable,
    // new keyframes still reach the live map.
    for (int k = 0; k < 10; ++k, ++seq) Feed(station, seq);
    const Result<std::vector<KeyframeRow>> stored = station.StoredKeyframes(id);
    ASSERT_TRUE(stored.ok()) << stored.status().ToString();
    EXPECT_GE(stored->size(), committed_before) << "nothing committed is lost";
    EXPECT_TRUE(station.Missions().ok());
    const Result<MissionInfo> info = station.Mission(id);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->map_keyframes, static_cast<int>(seq));
    EXPECT_TRUE(station.Tiles(id, std::nullopt).ok());
    EXPECT_TRUE(station.Events(id).ok());
    EXPECT_EQ(station.store_stats().failed, 0u) << "kept, not dropped";

    // Space returns: everything kept is written, once.
    std::filesystem::remove(filler);
    ASSERT_TRUE(WaitFor(station, [](const FleetState& f) { return f.store.writable; }))
        << "the store did not recover";
    EXPECT_EQ(sink.Count("store: the mission database is written again"), 1);
    ASSERT_TRUE(station.FlushStore().ok());
    EXPECT_EQ(station.StoredKeyframes(id)->size(), seq);
    EXPECT_EQ(station.Fleet().store.waiting, 0u);
    ASSERT_TRUE(station.AbortMission(id, "session 1").ok());
    ASSERT_TRUE(station.FlushStore().ok());
  }
  // The file itself: reopened, it has every keyframe, both alerts and the
  // mission's end.
  Result<std::unique_ptr<MissionStore>> reopened = OpenSqliteMissionStore(db);
  ASSERT_TRUE(reopened.ok()) << reopened.status().ToString();
  EXPECT_EQ((*reopened)->Keyframes(id)->size(), seq);
  EXPECT_EQ((*reopened)->GetMission(id)->state, "aborted");
  const Result<std::vector<EventRow>> events = (*reopened)->Events(id);
  ASSERT_TRUE(events.ok());
  int alerts = 0;
  for (const EventRow& e : *events) {
    alerts += e.message.rfind("store: ", 0) == 0;
  }
  EXPECT_EQ(alerts, 2);
}

}  // namespace
}  // namespace cartomatic::gcs
