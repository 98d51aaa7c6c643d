// What only the SQLite store does: survive a reopen and a SIGKILL, version its
// schema, refuse files that are not its own, bound its queue, and commit on
// its own (batch window, batch size) and on close.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "gcs_server/storage/mission_store.h"
#include "gcs_server/storage/schema.h"
#include "gcs_server/storage/sqlite_db.h"
#include "gcs_server/storage/store_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::gcs {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::AllOf;
using testing::ExpectSameKeyframe;
using testing::ExpectSameMission;
using testing::ExpectSameTile;
using ::testing::HasSubstr;
using testing::SampleKeyframe;
using testing::SampleMission;
using testing::SampleTile;
using testing::ScopedTempDir;
using namespace std::chrono_literals;

// The database opened by hand, to set up and inspect files around the store.
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK) << path;
  }
  ~RawDb() { sqlite3_close(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  void Exec(const std::string& sql) {
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
        << sql << ": " << (error ? error : "");
    sqlite3_free(error);
  }
  std::string QueryText(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
    std::string out;
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0)) {
      out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    return out;
  }

 private:
  sqlite3* db_ = nullptr;
};

std::unique_ptr<MissionStore> MustOpen(const std::string& path,
                                       const SqliteStoreOptions& options = {}) {
  auto store = OpenSqliteMissionStore(path, options);
  EXPECT_THAT(store, IsOk());
  return store.ok() ? std::move(store).value() : nullptr;
}

// Options under which the writer commits only on Flush, a mission op, or close.
SqliteStoreOptions CommitOnlyWhenAsked() {
  SqliteStoreOptions options;
  options.batch_window = 1h;
  options.max_batch_rows = 1000000;
  return options;
}

// Waits, without assuming how fast a loaded machine is, until `done` holds;
// false after a minute.
template <typename Fn>
bool Eventually(Fn&& done) {
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST(SqliteMissionStoreTest, ReopenFindsEverything) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  MissionRow mission = SampleMission();
  const KeyframeRow keyframe = SampleKeyframe(1, 2, 3);
  const TileRow tile = SampleTile(1, "global", 4, -5, 6, 7.5);
  int64_t event_id = 0;
  {
    auto store = MustOpen(path);
    ASSERT_NE(store, nullptr);
    auto id = store->CreateMission(mission);
    ASSERT_THAT(id, IsOk());
    mission.id = *id;
    mission.state = "finished";
    mission.end_reason = "time_limit";
    ASSERT_THAT(store->UpdateMission(mission), IsOk());
    store->AppendKeyframe(keyframe);
    store->AppendTile(tile);
    store->AppendPose(PoseRow{mission.id, 2, 1.0, Pose2(1, 2, 3), RobotMode::kExploring});
    store->AppendCoverage(CoverageRow{mission.id, 1.0, 1.0, 3.5, 0.25});
    EventRow event;
    event.mission = mission.id;
    event.kind = "mission";
    event.message = "finished";
    event_id = store->AppendEvent(event);
    // No Flush: closing commits what is queued.
  }
  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  auto got = store->GetMission(mission.id);
  ASSERT_THAT(got, IsOk());
  ExpectSameMission(*got, mission);
  auto keyframes = store->Keyframes(mission.id);
  ASSERT_THAT(keyframes, IsOk());
  ASSERT_EQ(keyframes->size(), 1u);
  ExpectSameKeyframe((*keyframes)[0], keyframe);
  auto tiles = store->LatestTiles(mission.id, "global");
  ASSERT_THAT(tiles, IsOk());
  ASSERT_EQ(tiles->size(), 1u);
  ExpectSameTile((*tiles)[0], tile);
  auto poses = store->Poses(mission.id);
  ASSERT_THAT(poses, IsOk());
  EXPECT_EQ(poses->size(), 1u);
  auto coverage = store->Coverage(mission.id);
  ASSERT_THAT(coverage, IsOk());
  ASSERT_EQ(coverage->size(), 1u);
  EXPECT_EQ((*coverage)[0].fraction, 0.25);
  auto events = store->Events(mission.id);
  ASSERT_THAT(events, IsOk());
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ((*events)[0].id, event_id);

  // Ids continue after the reopen; mission ids too.
  EXPECT_GT(store->AppendEvent(EventRow{}), event_id);
  auto second = store->CreateMission(SampleMission());
  ASSERT_THAT(second, IsOk());
  EXPECT_EQ(*second, mission.id + 1);
}

// Issue 15 §1: keyframes without intensities (older rows, scans without)
// read back with none; with them, exactly the codes written.
TEST(SqliteMissionStoreTest, KeyframeIntensitiesAreOptional) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  KeyframeRow with = SampleKeyframe(1, 2, 3);
  KeyframeRow without = SampleKeyframe(1, 2, 4);
  without.intensities.clear();
  {
    auto store = MustOpen(path);
    ASSERT_NE(store, nullptr);
    auto id = store->CreateMission(SampleMission());
    ASSERT_THAT(id, IsOk());
    with.mission = without.mission = *id;
    store->AppendKeyframe(with);
    store->AppendKeyframe(without);
  }
  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  auto keyframes = store->Keyframes(with.mission);
  ASSERT_THAT(keyframes, IsOk());
  ASSERT_EQ(keyframes->size(), 2u);
  ExpectSameKeyframe((*keyframes)[0], with);
  ExpectSameKeyframe((*keyframes)[1], without);
  EXPECT_TRUE((*keyframes)[1].intensities.empty());
  RawDb raw(path);
  EXPECT_EQ(raw.QueryText("SELECT COUNT(*) FROM keyframes WHERE intensities IS NULL"), "1");
}

TEST(SqliteMissionStoreTest, NewDatabaseIsInWalModeAtTheCurrentSchemaVersion) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  ASSERT_NE(MustOpen(path), nullptr);
  RawDb raw(path);
  EXPECT_EQ(raw.QueryText("PRAGMA user_version"), std::to_string(CurrentSchemaVersion()));
  EXPECT_EQ(raw.QueryText("PRAGMA journal_mode"), "wal");  // Persistent in the file.
  EXPECT_EQ(raw.QueryText("PRAGMA page_size"), "8192");
  for (const char* table :
       {"missions", "mission_robots", "keyframes", "map_tiles", "events", "poses", "coverage"}) {
    EXPECT_EQ(
        raw.QueryText(std::string("SELECT name FROM sqlite_schema WHERE name = '") + table + "'"),
        table);
  }
}

TEST(SqliteMissionStoreTest, DatabaseOfANewerSchemaIsRefusedNamingFileAndVersions) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  ASSERT_NE(MustOpen(path), nullptr);
  const int newer = CurrentSchemaVersion() + 1;
  RawDb(path).Exec("PRAGMA user_version = " + std::to_string(newer));

  auto store = OpenSqliteMissionStore(path);
  EXPECT_THAT(store, StatusIs(StatusCode::kFailedPrecondition,
                              AllOf(HasSubstr(path), HasSubstr(std::to_string(newer)),
                                    HasSubstr(std::to_string(CurrentSchemaVersion())))));
  // Left as it was.
  EXPECT_EQ(RawDb(path).QueryText("PRAGMA user_version"), std::to_string(newer));
}

TEST(SqliteMissionStoreTest, FileOfGarbageIsDataLossNamingTheFileAndLeftAlone) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  std::string garbage(8192, '\0');
  std::mt19937 rng(7);
  for (char& c : garbage) c = static_cast<char>(rng() & 0xff);
  std::ofstream(path, std::ios::binary) << garbage;

  auto store = OpenSqliteMissionStore(path);
  EXPECT_THAT(store, StatusIs(StatusCode::kDataLoss, HasSubstr(path)));
  std::ifstream in(path, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(after == garbage) << "the refused file was modified";
}

TEST(SqliteMissionStoreTest, DatabaseOfAnotherApplicationIsRefused) {
  ScopedTempDir dir;
  const std::string path = dir.File("other.db");
  RawDb(path).Exec("CREATE TABLE notes (body TEXT)");
  auto store = OpenSqliteMissionStore(path);
  EXPECT_THAT(store, StatusIs(StatusCode::kFailedPrecondition,
                              AllOf(HasSubstr(path), HasSubstr("another application"))));
  EXPECT_EQ(RawDb(path).QueryText("SELECT count(*) FROM sqlite_schema"), "1");
}

TEST(SqliteMissionStoreTest, UnwritablePathsAreClearErrors) {
  ScopedTempDir dir;
  const std::string missing_folder = dir.File("no/such/folder/missions.db");
  EXPECT_THAT(OpenSqliteMissionStore(missing_folder),
              StatusIs(StatusCode::kNotFound,
                       AllOf(HasSubstr(missing_folder), HasSubstr("does not exist"))));
  EXPECT_THAT(
      OpenSqliteMissionStore(dir.path()),
      StatusIs(StatusCode::kUnavailable, AllOf(HasSubstr(dir.path()), HasSubstr("folder"))));
}

TEST(SqliteMissionStoreTest, ReadOnlyFileOrFolderIsUnavailable) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes regardless of permissions";
  ScopedTempDir dir;
  const std::string file = dir.File("missions.db");
  ASSERT_NE(MustOpen(file), nullptr);
  ASSERT_EQ(::chmod(file.c_str(), 0444), 0);
  EXPECT_THAT(OpenSqliteMissionStore(file),
              StatusIs(StatusCode::kUnavailable, AllOf(HasSubstr(file), HasSubstr("read-only"))));

  const std::string folder = dir.File("read_only");
  std::filesystem::create_directory(folder);
  ASSERT_EQ(::chmod(folder.c_str(), 0555), 0);
  const std::string in_folder = folder + "/missions.db";
  EXPECT_THAT(
      OpenSqliteMissionStore(in_folder),
      StatusIs(StatusCode::kUnavailable, AllOf(HasSubstr(in_folder), HasSubstr("writable"))));
  ::chmod(folder.c_str(), 0755);
}

TEST(SqliteMissionStoreTest, ReadsSeeCommittedRowsOnly) {
  ScopedTempDir dir;
  auto store = MustOpen(dir.File("missions.db"), CommitOnlyWhenAsked());
  ASSERT_NE(store, nullptr);
  auto mission = store->CreateMission(SampleMission());
  ASSERT_THAT(mission, IsOk());
  store->AppendKeyframe(SampleKeyframe(*mission, 1, 0));
  auto before = store->Keyframes(*mission);
  ASSERT_THAT(before, IsOk());
  EXPECT_TRUE(before->empty());  // Queued, not committed.
  ASSERT_THAT(store->Flush(), IsOk());
  auto after = store->Keyframes(*mission);
  ASSERT_THAT(after, IsOk());
  EXPECT_EQ(after->size(), 1u);
}

TEST(SqliteMissionStoreTest, MissionOpsCommitAtOnceTogetherWithTheRowsQueuedBefore) {
  ScopedTempDir dir;
  auto store = MustOpen(dir.File("missions.db"), CommitOnlyWhenAsked());
  ASSERT_NE(store, nullptr);
  EventRow event;
  event.message = "before the mission";
  const int64_t event_id = store->AppendEvent(event);
  // Returns although the batch window is an hour.
  auto mission = store->CreateMission(SampleMission());
  ASSERT_THAT(mission, IsOk());
  auto events = store->Events(0);
  ASSERT_THAT(events, IsOk());
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ((*events)[0].id, event_id);

  // A row queued before UpdateMission of a mission created in between.
  store->AppendKeyframe(SampleKeyframe(*mission, 1, 0));
  MissionRow update = SampleMission();
  update.id = *mission;
  update.state = "finished";
  ASSERT_THAT(store->UpdateMission(update), IsOk());
  auto keyframes = store->Keyframes(*mission);
  ASSERT_THAT(keyframes, IsOk());
  EXPECT_EQ(keyframes->size(), 1u);
}

TEST(SqliteMissionStoreTest, WriterCommitsWithinTheBatchWindowWithoutFlush) {
  ScopedTempDir dir;
  SqliteStoreOptions options;
  options.batch_window = 10ms;
  auto store = MustOpen(dir.File("missions.db"), options);
  ASSERT_NE(store, nullptr);
  store->AppendEvent(EventRow{});
  EXPECT_TRUE(Eventually([&] { return store->stats().committed == 1; }));
  auto events = store->Events(0);
  ASSERT_THAT(events, IsOk());
  EXPECT_EQ(events->size(), 1u);
}

TEST(SqliteMissionStoreTest, WriterCommitsAFullBatchWithoutWaitingForTheWindow) {
  ScopedTempDir dir;
  SqliteStoreOptions options = CommitOnlyWhenAsked();
  options.max_batch_rows = 10;
  auto store = MustOpen(dir.File("missions.db"), options);
  ASSERT_NE(store, nullptr);
  for (int i = 0; i < 10; ++i) store->AppendEvent(EventRow{});
  EXPECT_TRUE(Eventually([&] { return store->stats().committed == 10; }));
}

TEST(SqliteMissionStoreTest, RowsBeyondTheQueueBoundAreDroppedAndCounted) {
  ScopedTempDir dir;
  SqliteStoreOptions options = CommitOnlyWhenAsked();
  options.max_queue_rows = 3;
  auto store = MustOpen(dir.File("missions.db"), options);
  ASSERT_NE(store, nullptr);
  auto mission = store->CreateMission(SampleMission());
  ASSERT_THAT(mission, IsOk());
  for (uint32_t seq = 0; seq < 10; ++seq) store->AppendKeyframe(SampleKeyframe(*mission, 1, seq));
  EXPECT_EQ(store->AppendEvent(EventRow{}), 0);  // Dropped: no id.
  EXPECT_THAT(store->Flush(), StatusIs(StatusCode::kUnavailable, HasSubstr("queue is full")));

  const StoreStats stats = store->stats();
  EXPECT_EQ(stats.queued, 11u);
  EXPECT_EQ(stats.committed, 3u);
  EXPECT_EQ(stats.failed, 8u);
  auto keyframes = store->Keyframes(*mission);
  ASSERT_THAT(keyframes, IsOk());
  ASSERT_EQ(keyframes->size(), 3u);  // The first three, in order.
  EXPECT_EQ((*keyframes)[2].seq, 2u);

  // Room again once the queue is committed.
  EXPECT_EQ(store->AppendEvent(EventRow{}), 1);
  EXPECT_THAT(store->Flush(), IsOk());
}

TEST(SqliteMissionStoreTest, DamagedBlobsAreDataLossNamingTheFileAndTheRow) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  {
    auto store = MustOpen(path);
    ASSERT_NE(store, nullptr);
    ASSERT_THAT(store->CreateMission(SampleMission()), IsOk());
    store->AppendKeyframe(SampleKeyframe(1, 1, 17));
    store->AppendTile(SampleTile(1, "global", 2, 3, 4, 1.0));
  }
  {
    RawDb raw(path);
    raw.Exec("UPDATE keyframes SET ranges = x'789c0102'");
    raw.Exec("UPDATE map_tiles SET data = zeroblob(10)");
  }
  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  EXPECT_THAT(store->Keyframes(1),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr(path), HasSubstr("seq 17"))));
  EXPECT_THAT(store->LatestTiles(1, "global"),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr(path), HasSubstr("tile 2,3"))));
}

TEST(SqliteMissionStoreTest, RgbdKeyframesSurviveAReopenAndDamageIsDataLoss) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  const RgbdKeyframeRow keyframe = testing::SampleRgbdKeyframe(1, 2, 3, 4.5);
  {
    auto store = MustOpen(path);
    ASSERT_NE(store, nullptr);
    ASSERT_THAT(store->CreateMission(SampleMission()), IsOk());
    store->AppendRgbdKeyframe(keyframe);
    RgbdKeyframeRow wrong = testing::SampleRgbdKeyframe(1, 2, 4, 5.0);
    wrong.depth_mm.pop_back();  // 11 depths for 4 x 3: refused by the writer, counted.
    store->AppendRgbdKeyframe(wrong);
    EXPECT_THAT(store->Flush(), StatusIs(StatusCode::kInvalidArgument,
                                         AllOf(HasSubstr("seq 4"), HasSubstr("11 depths"))));
  }
  {
    auto store = MustOpen(path);
    ASSERT_NE(store, nullptr);
    auto got = store->RgbdKeyframes(1);
    ASSERT_THAT(got, IsOk());
    ASSERT_EQ(got->size(), 1u);
    testing::ExpectSameRgbdKeyframe((*got)[0], keyframe);
  }
  RawDb(path).Exec("UPDATE rgbd_keyframes SET data = x'789c0102'");
  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  EXPECT_THAT(store->RgbdKeyframes(1),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr(path), HasSubstr("seq 3"))));
}

// A database of schema version 2 (before the RGB-D keyframes) opens: it is
// migrated to the current version, its rows are kept, and it takes RGB-D
// keyframes.
TEST(SqliteMissionStoreTest, VersionTwoDatabaseOpensAndGainsTheRgbdTable) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  {
    auto db = internal::Db::Open(path, /*read_only=*/false);
    ASSERT_THAT(db, IsOk());
    const internal::Schema& current = internal::MissionStoreSchema();
    const internal::Schema v2{current.application_id, current.steps.first(2)};
    ASSERT_THAT(internal::Migrate(**db, v2), IsOk());
    ASSERT_THAT((*db)->Exec("INSERT INTO missions (id, state, time_limit_s, strategy, "
                            "created_wall_ms, explored_m2) VALUES (5, 'finished', 0, '', 1, 2)",
                            "test insert"),
                IsOk());
  }
  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  auto got = store->GetMission(5);
  ASSERT_THAT(got, IsOk());
  EXPECT_EQ(got->state, "finished");
  store->AppendRgbdKeyframe(testing::SampleRgbdKeyframe(5, 0, 0, 1.0));
  ASSERT_THAT(store->Flush(), IsOk());
  auto rgbd = store->RgbdKeyframes(5);
  ASSERT_THAT(rgbd, IsOk());
  EXPECT_EQ(rgbd->size(), 1u);
  EXPECT_EQ(CurrentSchemaVersion(), 5);
}

// Schema version 5 (rgbd11): keyframes written by a version-4 store (no
// mount columns) read back with the LIDAR at the robot's centre; new rows
// keep their mount.
TEST(SqliteMissionStoreTest, VersionFourKeyframesReadWithTheMountAtZero) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  {
    auto db = internal::Db::Open(path, /*read_only=*/false);
    ASSERT_THAT(db, IsOk());
    const internal::Schema& current = internal::MissionStoreSchema();
    const internal::Schema v4{current.application_id, current.steps.first(4)};
    ASSERT_THAT(internal::Migrate(**db, v4), IsOk());
    ASSERT_THAT((*db)->Exec("INSERT INTO missions (id, state, time_limit_s, strategy, "
                            "created_wall_ms, explored_m2) VALUES (7, 'finished', 0, '', 1, 2)",
                            "test insert"),
                IsOk());
    ASSERT_THAT(
        (*db)->Exec("INSERT INTO keyframes (mission, robot, seq, t, x, y, theta, "
                    "angle_min, angle_increment, range_min, range_max, beams, ranges) "
                    "VALUES (7, 1, 0, 2.5, 1, 2, 0.5, -1, 0.5, 0.1, 30, 0, x'789c030000000001')",
                    "test insert"),
        IsOk());
  }
  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  KeyframeRow fresh = SampleKeyframe(7, 1, 1);
  store->AppendKeyframe(fresh);
  ASSERT_THAT(store->Flush(), IsOk());
  auto keyframes = store->Keyframes(7);
  ASSERT_THAT(keyframes, IsOk());
  ASSERT_EQ(keyframes->size(), 2u);
  const KeyframeRow& old = (*keyframes)[0];
  EXPECT_EQ(old.pose.x(), 1.0);
  EXPECT_EQ(old.sensor_in_robot.x(), 0.0);
  EXPECT_EQ(old.sensor_in_robot.y(), 0.0);
  EXPECT_EQ(old.sensor_in_robot.theta(), 0.0);
  ExpectSameKeyframe((*keyframes)[1], fresh);
}

// The durability contract: everything flushed before a SIGKILL is there after
// a restart (recovered from the WAL), and what was queued after the last flush
// is there as a prefix or not at all, never torn.
TEST(SqliteMissionStoreTest, KillAndRestartKeepsEveryFlushedRow) {
  ScopedTempDir dir;
  const std::string path = dir.File("missions.db");
  constexpr uint32_t kFlushed = 300;
  constexpr uint32_t kInFlight = 200;
  std::fflush(nullptr);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child: no gtest here; its exit code tells the parent what failed.
    SqliteStoreOptions options;
    options.batch_window = 2ms;  // Batches keep committing up to the kill.
    auto store = OpenSqliteMissionStore(path, options);
    if (!store.ok()) ::_exit(10);
    auto mission = (*store)->CreateMission(SampleMission());
    if (!mission.ok() || *mission != 1) ::_exit(11);
    for (uint32_t seq = 0; seq < kFlushed; ++seq) {
      (*store)->AppendKeyframe(SampleKeyframe(1, 1, seq));
    }
    if (!(*store)->Flush().ok()) ::_exit(12);
    for (uint32_t seq = kFlushed; seq < kFlushed + kInFlight; ++seq) {
      (*store)->AppendKeyframe(SampleKeyframe(1, 1, seq));
    }
    ::raise(SIGKILL);
    ::_exit(13);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with code " << WEXITSTATUS(status);
  ASSERT_EQ(WTERMSIG(status), SIGKILL);
  // Killed with the connection open: the WAL is still there to recover from.
  EXPECT_TRUE(std::filesystem::exists(path + "-wal"));

  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  auto mission = store->GetMission(1);
  ASSERT_THAT(mission, IsOk());
  EXPECT_EQ(mission->robots, SampleMission().robots);
  auto keyframes = store->Keyframes(1);
  ASSERT_THAT(keyframes, IsOk());
  ASSERT_GE(keyframes->size(), kFlushed);
  ASSERT_LE(keyframes->size(), kFlushed + kInFlight);
  for (size_t i = 0; i < keyframes->size(); ++i) {
    ASSERT_EQ((*keyframes)[i].seq, i) << "not a prefix of the appended rows";
  }
  ExpectSameKeyframe((*keyframes)[kFlushed - 1], SampleKeyframe(1, 1, kFlushed - 1));
  ExpectSameKeyframe(keyframes->back(), SampleKeyframe(1, 1, keyframes->back().seq));

  // And the recovered store takes new rows.
  store->AppendKeyframe(SampleKeyframe(1, 2, 0));
  EXPECT_THAT(store->Flush(), IsOk());
}

}  // namespace
}  // namespace cartomatic::gcs
