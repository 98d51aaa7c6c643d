// The behaviour both mission stores share, run against each (typed tests).
// Every test flushes before it reads: a no-op for the memory store, the
// commit of the queue for the SQLite one.
#include "gcs_server/storage/mission_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thread>

#include "gcs_server/storage/store_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::gcs {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::ElementsAre;
using testing::ExpectSameKeyframe;
using testing::ExpectSameMission;
using testing::ExpectSamePose;
using testing::ExpectSameTile;
using ::testing::HasSubstr;
using testing::SampleKeyframe;
using testing::SampleMission;
using testing::SampleTile;

struct MemoryStore {
  static std::unique_ptr<MissionStore> Open(const std::string& /*folder*/) {
    return NewMemoryMissionStore();
  }
};

struct SqliteStore {
  static std::unique_ptr<MissionStore> Open(const std::string& folder) {
    auto store = OpenSqliteMissionStore(folder + "/missions.db");
    EXPECT_THAT(store, IsOk());
    return store.ok() ? std::move(store).value() : nullptr;
  }
};

template <typename Impl>
class MissionStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = Impl::Open(dir_.path());
    ASSERT_NE(store_, nullptr);
  }

  int64_t NewMission() {
    auto id = store_->CreateMission(SampleMission());
    EXPECT_THAT(id, IsOk());
    return id.ok() ? *id : 0;
  }

  // Three tiles with several versions each (versions increase within the layer).
  std::vector<TileRow> AppendTileHistory(int64_t mission) {
    const std::vector<TileRow> history = {
        SampleTile(mission, "global", 0, 0, 1, 1.0), SampleTile(mission, "global", 1, 0, 2, 1.0),
        SampleTile(mission, "global", 0, 0, 3, 2.0), SampleTile(mission, "global", 0, 1, 4, 3.0),
        SampleTile(mission, "global", 1, 0, 5, 4.0), SampleTile(mission, "global", 0, 0, 6, 5.0),
    };
    for (const TileRow& t : history) store_->AppendTile(t);
    EXPECT_THAT(store_->Flush(), IsOk());
    return history;
  }

  testing::ScopedTempDir dir_;  // Before store_: outlives it.
  std::unique_ptr<MissionStore> store_;
};

struct ImplName {
  template <typename T>
  static std::string GetName(int) {
    return std::is_same_v<T, MemoryStore> ? "Memory" : "Sqlite";
  }
};

using Implementations = ::testing::Types<MemoryStore, SqliteStore>;
TYPED_TEST_SUITE(MissionStoreTest, Implementations, ImplName);

TYPED_TEST(MissionStoreTest, MissionRoundTripsWithEveryField) {
  MissionRow full = SampleMission();
  full.state = "finished";
  full.ended_t = 900.5;
  full.end_reason = "all_finished";
  full.coverage = 0.875;
  full.adopted_t = 12.0;
  auto id = this->store_->CreateMission(full);
  ASSERT_THAT(id, IsOk());
  EXPECT_EQ(*id, 1);
  full.id = *id;

  MissionRow bare;  // Optionals unset, no robots, empty strategy.
  bare.created_wall_ms = 5;
  auto bare_id = this->store_->CreateMission(bare);
  ASSERT_THAT(bare_id, IsOk());
  EXPECT_EQ(*bare_id, 2);
  bare.id = *bare_id;

  auto got = this->store_->GetMission(full.id);
  ASSERT_THAT(got, IsOk());
  ExpectSameMission(*got, full);
  auto got_bare = this->store_->GetMission(bare.id);
  ASSERT_THAT(got_bare, IsOk());
  ExpectSameMission(*got_bare, bare);
}

// An adopted mission keeps the id the fleet knows it by (docs/operations.md
// "A station that starts late"); the next created one goes above it.
TYPED_TEST(MissionStoreTest, CreateMissionKeepsAGivenIdAndRefusesATakenOne) {
  MissionRow m = SampleMission();
  m.id = 42;
  m.adopted_t = 15.5;
  auto id = this->store_->CreateMission(m);
  ASSERT_THAT(id, IsOk());
  EXPECT_EQ(*id, 42);
  auto got = this->store_->GetMission(42);
  ASSERT_THAT(got, IsOk());
  ExpectSameMission(*got, m);
  auto again = this->store_->CreateMission(m);
  EXPECT_FALSE(again.ok());
  EXPECT_THAT(this->store_->GetMission(42), IsOk());
  MissionRow next = SampleMission();
  auto next_id = this->store_->CreateMission(next);
  ASSERT_THAT(next_id, IsOk());
  EXPECT_EQ(*next_id, 43);
  EXPECT_EQ(this->store_->GetMission(43)->adopted_t, std::nullopt);
}

TYPED_TEST(MissionStoreTest, ListMissionsNewestFirst) {
  for (int i = 0; i < 3; ++i) this->NewMission();
  auto missions = this->store_->ListMissions();
  ASSERT_THAT(missions, IsOk());
  ASSERT_EQ(missions->size(), 3u);
  EXPECT_EQ((*missions)[0].id, 3);
  EXPECT_EQ((*missions)[1].id, 2);
  EXPECT_EQ((*missions)[2].id, 1);
  EXPECT_EQ((*missions)[0].robots, SampleMission().robots);
}

TYPED_TEST(MissionStoreTest, UpdateMissionReplacesEveryField) {
  const int64_t id = this->NewMission();
  MissionRow m = SampleMission();
  m.id = id;
  m.state = "aborted";
  m.robots = {7};
  m.started_t.reset();
  m.ended_t = 12.0;
  m.end_reason = "aborted";
  m.explored_m2 = 99.5;
  m.coverage = 0.5;
  ASSERT_THAT(this->store_->UpdateMission(m), IsOk());
  auto got = this->store_->GetMission(id);
  ASSERT_THAT(got, IsOk());
  ExpectSameMission(*got, m);
}

TYPED_TEST(MissionStoreTest, UpdateOfAnUnknownMissionIsNotFound) {
  this->NewMission();
  MissionRow m = SampleMission();
  m.id = 5;
  EXPECT_THAT(this->store_->UpdateMission(m),
              StatusIs(StatusCode::kNotFound, HasSubstr("mission 5")));
  EXPECT_THAT(this->store_->GetMission(5), StatusIs(StatusCode::kNotFound, HasSubstr("5")));
}

TYPED_TEST(MissionStoreTest, KeyframesRoundTripInRobotSeqOrder) {
  const int64_t mission = this->NewMission();
  // Appended out of order; two robots.
  const std::vector<KeyframeRow> rows = {
      SampleKeyframe(mission, 2, 0), SampleKeyframe(mission, 1, 1), SampleKeyframe(mission, 1, 0)};
  KeyframeRow empty = SampleKeyframe(mission, 3, 9);
  empty.ranges_mm.clear();  // A scan with no beams is kept as such.
  empty.intensities.clear();
  for (const KeyframeRow& k : rows) this->store_->AppendKeyframe(k);
  this->store_->AppendKeyframe(empty);
  ASSERT_THAT(this->store_->Flush(), IsOk());

  auto all = this->store_->Keyframes(mission);
  ASSERT_THAT(all, IsOk());
  ASSERT_EQ(all->size(), 4u);
  ExpectSameKeyframe((*all)[0], rows[2]);
  ExpectSameKeyframe((*all)[1], rows[1]);
  ExpectSameKeyframe((*all)[2], rows[0]);
  ExpectSameKeyframe((*all)[3], empty);

  auto robot1 = this->store_->Keyframes(mission, 1);
  ASSERT_THAT(robot1, IsOk());
  ASSERT_EQ(robot1->size(), 2u);
  EXPECT_EQ((*robot1)[0].seq, 0u);
  EXPECT_EQ((*robot1)[1].seq, 1u);
  auto none = this->store_->Keyframes(mission + 1);
  ASSERT_THAT(none, IsOk());
  EXPECT_TRUE(none->empty());
}

TYPED_TEST(MissionStoreTest, KeyframeWithTheKeyOfAStoredOneReplacesIt) {
  const int64_t mission = this->NewMission();
  this->store_->AppendKeyframe(SampleKeyframe(mission, 1, 4));
  KeyframeRow again = SampleKeyframe(mission, 1, 4);
  again.t = 99.0;
  again.ranges_mm.assign(5, 1234);
  again.intensities.assign(5, 77);
  this->store_->AppendKeyframe(again);
  ASSERT_THAT(this->store_->Flush(), IsOk());
  auto all = this->store_->Keyframes(mission);
  ASSERT_THAT(all, IsOk());
  ASSERT_EQ(all->size(), 1u);
  ExpectSameKeyframe((*all)[0], again);
}

// Issue 14 §4: the 3D map's keyframes, with and without colour, in (robot,
// seq, t) order; a restarted node's seq 0 (another stamp) is another row.
TYPED_TEST(MissionStoreTest, RgbdKeyframesRoundTripInRobotSeqTimeOrder) {
  const int64_t m = this->NewMission();
  const RgbdKeyframeRow a = testing::SampleRgbdKeyframe(m, 2, 0, 40.0);
  const RgbdKeyframeRow b = testing::SampleRgbdKeyframe(m, 1, 1, 12.5, /*colour=*/false);
  const RgbdKeyframeRow c = testing::SampleRgbdKeyframe(m, 1, 0, 11.25);
  const RgbdKeyframeRow restarted = testing::SampleRgbdKeyframe(m, 1, 0, 90.0);
  for (const RgbdKeyframeRow& r : {a, b, c, restarted}) this->store_->AppendRgbdKeyframe(r);
  RgbdKeyframeRow replaced = b;
  replaced.pose = Pose2(9, 9, 0.5);
  this->store_->AppendRgbdKeyframe(replaced);  // Same key: replaces b.
  this->store_->AppendRgbdKeyframe(testing::SampleRgbdKeyframe(m + 1, 1, 0, 1.0));  // No mission.
  EXPECT_THAT(this->store_->Flush(), StatusIs(StatusCode::kInvalidArgument, HasSubstr("mission")));
  auto got = this->store_->RgbdKeyframes(m);
  ASSERT_THAT(got, IsOk());
  ASSERT_EQ(got->size(), 4u);
  testing::ExpectSameRgbdKeyframe((*got)[0], c);
  testing::ExpectSameRgbdKeyframe((*got)[1], restarted);
  testing::ExpectSameRgbdKeyframe((*got)[2], replaced);
  EXPECT_TRUE((*got)[2].rgb.empty());
  testing::ExpectSameRgbdKeyframe((*got)[3], a);
  auto none = this->store_->RgbdKeyframes(m + 7);
  ASSERT_THAT(none, IsOk());
  EXPECT_TRUE(none->empty());
}

TYPED_TEST(MissionStoreTest, TileCellsRoundTripIdentical) {
  const int64_t mission = this->NewMission();
  TileRow tile = SampleTile(mission, "global", -3, 7, 1, 2.5);
  tile.level = 2;
  tile.resolution = 0.2;
  tile.cells[0] = 0;
  tile.cells[kTileCells - 1] = 100;
  this->store_->AppendTile(tile);
  ASSERT_THAT(this->store_->Flush(), IsOk());
  auto tiles = this->store_->LatestTiles(mission, "global");
  ASSERT_THAT(tiles, IsOk());
  ASSERT_EQ(tiles->size(), 1u);
  ExpectSameTile((*tiles)[0], tile);
}

std::vector<uint64_t> Versions(const std::vector<TileRow>& tiles) {
  std::vector<uint64_t> v;
  for (const TileRow& t : tiles) v.push_back(t.version);
  return v;
}

TYPED_TEST(MissionStoreTest, LatestTilesTakesEachTilesNewestVersion) {
  const int64_t mission = this->NewMission();
  const std::vector<TileRow> history = this->AppendTileHistory(mission);
  auto tiles = this->store_->LatestTiles(mission, "global");
  ASSERT_THAT(tiles, IsOk());
  ASSERT_THAT(Versions(*tiles), ElementsAre(4u, 5u, 6u));
  ExpectSameTile((*tiles)[0], history[3]);
  ExpectSameTile((*tiles)[1], history[4]);
  ExpectSameTile((*tiles)[2], history[5]);
}

TYPED_TEST(MissionStoreTest, LatestTilesUntilTakesTheVersionsOfThatTime) {
  const int64_t mission = this->NewMission();
  const std::vector<TileRow> history = this->AppendTileHistory(mission);

  auto at_2 = this->store_->LatestTiles(mission, "global", 2.0);  // t <= until: inclusive.
  ASSERT_THAT(at_2, IsOk());
  ASSERT_THAT(Versions(*at_2), ElementsAre(2u, 3u));  // Tile (0, 1) does not exist yet.
  ExpectSameTile((*at_2)[0], history[1]);
  ExpectSameTile((*at_2)[1], history[2]);

  auto at_4_5 = this->store_->LatestTiles(mission, "global", 4.5);
  ASSERT_THAT(at_4_5, IsOk());
  EXPECT_THAT(Versions(*at_4_5), ElementsAre(3u, 4u, 5u));

  auto before = this->store_->LatestTiles(mission, "global", 0.5);
  ASSERT_THAT(before, IsOk());
  EXPECT_TRUE(before->empty());
}

TYPED_TEST(MissionStoreTest, TilesSinceReturnsTheLatestOfTilesChangedAfter) {
  const int64_t mission = this->NewMission();
  const std::vector<TileRow> history = this->AppendTileHistory(mission);
  auto since_3 = this->store_->TilesSince(mission, "global", 3);
  ASSERT_THAT(since_3, IsOk());
  ASSERT_THAT(Versions(*since_3), ElementsAre(4u, 5u, 6u));
  ExpectSameTile((*since_3)[2], history[5]);

  auto since_5 = this->store_->TilesSince(mission, "global", 5);
  ASSERT_THAT(since_5, IsOk());
  EXPECT_THAT(Versions(*since_5), ElementsAre(6u));

  auto since_0 = this->store_->TilesSince(mission, "global", 0);
  ASSERT_THAT(since_0, IsOk());
  EXPECT_THAT(Versions(*since_0), ElementsAre(4u, 5u, 6u));

  auto none = this->store_->TilesSince(mission, "global", 6);
  ASSERT_THAT(none, IsOk());
  EXPECT_TRUE(none->empty());
}

TYPED_TEST(MissionStoreTest, TilesAreKeptApartByMissionLayerAndLevel) {
  const int64_t a = this->NewMission();
  const int64_t b = this->NewMission();
  this->store_->AppendTile(SampleTile(a, "global", 0, 0, 1, 1.0));
  this->store_->AppendTile(SampleTile(a, "robot/1", 0, 0, 1, 1.0));
  TileRow coarse = SampleTile(a, "global", 0, 0, 2, 1.0);
  coarse.level = 1;
  this->store_->AppendTile(coarse);
  this->store_->AppendTile(SampleTile(b, "global", 0, 0, 7, 1.0));
  ASSERT_THAT(this->store_->Flush(), IsOk());

  auto global_a = this->store_->LatestTiles(a, "global");
  ASSERT_THAT(global_a, IsOk());
  ASSERT_EQ(global_a->size(), 2u);  // Level 0 and level 1 are different tiles.
  EXPECT_EQ((*global_a)[0].level, 0);
  EXPECT_EQ((*global_a)[1].level, 1);
  auto robot_a = this->store_->LatestTiles(a, "robot/1");
  ASSERT_THAT(robot_a, IsOk());
  ASSERT_EQ(robot_a->size(), 1u);
  EXPECT_EQ((*robot_a)[0].layer, "robot/1");
  auto global_b = this->store_->TilesSince(b, "global", 0);
  ASSERT_THAT(global_b, IsOk());
  EXPECT_THAT(Versions(*global_b), ElementsAre(7u));
  auto missing = this->store_->LatestTiles(a, "robot/2");
  ASSERT_THAT(missing, IsOk());
  EXPECT_TRUE(missing->empty());
}

TYPED_TEST(MissionStoreTest, EventIdsIncreaseAndEventsRoundTrip) {
  const int64_t mission = this->NewMission();
  EventRow outside;  // mission 0: outside any mission.
  outside.wall_ms = 1700000000000;
  outside.kind = "command";
  outside.who = "session 3";
  outside.message = "login";
  EventRow alert;
  alert.mission = mission;
  alert.wall_ms = 1700000000500;
  alert.t = 12.5;
  alert.kind = "alert";
  alert.severity = "warning";
  alert.robot = 2;
  alert.who = "system";
  alert.message = "battery low: 18 %";

  const int64_t first = this->store_->AppendEvent(outside);
  const int64_t second = this->store_->AppendEvent(alert);
  const int64_t third = this->store_->AppendEvent(alert);
  EXPECT_EQ(first, 1);
  EXPECT_GT(second, first);
  EXPECT_GT(third, second);
  ASSERT_THAT(this->store_->Flush(), IsOk());

  auto events = this->store_->Events(mission);
  ASSERT_THAT(events, IsOk());
  ASSERT_EQ(events->size(), 2u);
  const EventRow& e = (*events)[0];
  EXPECT_EQ(e.id, second);
  EXPECT_EQ(e.mission, mission);
  EXPECT_EQ(e.wall_ms, alert.wall_ms);
  EXPECT_EQ(e.t, alert.t);
  EXPECT_EQ(e.kind, alert.kind);
  EXPECT_EQ(e.severity, alert.severity);
  EXPECT_EQ(e.robot, alert.robot);
  EXPECT_EQ(e.who, alert.who);
  EXPECT_EQ(e.message, alert.message);
  EXPECT_EQ((*events)[1].id, third);

  auto outside_events = this->store_->Events(0);
  ASSERT_THAT(outside_events, IsOk());
  ASSERT_EQ(outside_events->size(), 1u);
  EXPECT_EQ((*outside_events)[0].id, first);
  EXPECT_EQ((*outside_events)[0].robot, std::nullopt);
  EXPECT_EQ((*outside_events)[0].severity, "info");
}

TYPED_TEST(MissionStoreTest, PosesInRobotTimeOrderAndCoverageInTimeOrder) {
  const int64_t mission = this->NewMission();
  const PoseRow p1{mission, 2, 1.0, Pose2(1.0, 2.0, 0.5), RobotMode::kExploring};
  const PoseRow p2{mission, 1, 3.0, Pose2(-1.0, 0.25, -3.0), RobotMode::kReturning};
  const PoseRow p3{mission, 1, 2.0, Pose2(0.0, 0.0, 3.1), RobotMode::kExploring};
  for (const PoseRow& p : {p1, p2, p3}) this->store_->AppendPose(p);
  const CoverageRow c1{mission, 20.0, 19.5, 40.25, 0.5};
  const CoverageRow c2{mission, 10.0, 9.5, 20.125, std::nullopt};
  this->store_->AppendCoverage(c1);
  this->store_->AppendCoverage(c2);
  ASSERT_THAT(this->store_->Flush(), IsOk());

  auto poses = this->store_->Poses(mission);
  ASSERT_THAT(poses, IsOk());
  ASSERT_EQ(poses->size(), 3u);
  const PoseRow* expected[] = {&p3, &p2, &p1};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ((*poses)[i].mission, mission);
    EXPECT_EQ((*poses)[i].robot, expected[i]->robot);
    EXPECT_EQ((*poses)[i].t, expected[i]->t);
    ExpectSamePose((*poses)[i].pose, expected[i]->pose);
    EXPECT_EQ((*poses)[i].mode, expected[i]->mode);
  }

  auto coverage = this->store_->Coverage(mission);
  ASSERT_THAT(coverage, IsOk());
  ASSERT_EQ(coverage->size(), 2u);
  EXPECT_EQ((*coverage)[0].t, c2.t);
  EXPECT_EQ((*coverage)[0].elapsed_s, c2.elapsed_s);
  EXPECT_EQ((*coverage)[0].explored_m2, c2.explored_m2);
  EXPECT_EQ((*coverage)[0].fraction, std::nullopt);
  EXPECT_EQ((*coverage)[1].t, c1.t);
  EXPECT_EQ((*coverage)[1].fraction, c1.fraction);
}

TYPED_TEST(MissionStoreTest, RowsOfAnUnknownMissionAreCountedAsFailed) {
  const int64_t mission = this->NewMission();
  this->store_->AppendKeyframe(SampleKeyframe(mission, 1, 0));
  this->store_->AppendKeyframe(SampleKeyframe(9, 1, 0));
  this->store_->AppendTile(SampleTile(9, "global", 0, 0, 1, 1.0));
  this->store_->AppendPose(PoseRow{9, 1, 1.0, Pose2(), RobotMode::kExploring});
  this->store_->AppendCoverage(CoverageRow{9, 1.0, 1.0, 1.0, std::nullopt});
  this->store_->AppendKeyframe(SampleKeyframe(mission, 1, 1));
  EXPECT_THAT(this->store_->Flush(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("mission 9")));
  // Reported once: the next flush has nothing new to report.
  EXPECT_THAT(this->store_->Flush(), IsOk());

  auto kept = this->store_->Keyframes(mission);
  ASSERT_THAT(kept, IsOk());
  EXPECT_EQ(kept->size(), 2u);  // The other rows of the batch are committed.
  const StoreStats stats = this->store_->stats();
  EXPECT_EQ(stats.queued, 6u);
  EXPECT_EQ(stats.committed, 2u);
  EXPECT_EQ(stats.failed, 4u);
  EXPECT_THAT(stats.last_error, HasSubstr("mission 9"));
}

TYPED_TEST(MissionStoreTest, ConcurrentAppendersAndReadersSeeEveryRowAfterFlush) {
  const int64_t mission = this->NewMission();
  constexpr int kRobots = 3;
  constexpr int kPerRobot = 100;
  std::vector<std::thread> threads;
  for (int robot = 1; robot <= kRobots; ++robot) {
    threads.emplace_back([&, robot] {
      for (int seq = 0; seq < kPerRobot; ++seq) {
        this->store_->AppendKeyframe(SampleKeyframe(mission, robot, static_cast<uint32_t>(seq)));
        this->store_->AppendPose(
            PoseRow{mission, robot, seq * 0.1, Pose2(), RobotMode::kExploring});
      }
    });
  }
  threads.emplace_back([&] {  // A reader meanwhile: any committed prefix is fine.
    for (int i = 0; i < 20; ++i) {
      auto keyframes = this->store_->Keyframes(mission);
      EXPECT_THAT(keyframes, IsOk());
      if (keyframes.ok()) {
        EXPECT_LE(keyframes->size(), size_t{kRobots * kPerRobot});
      }
    }
  });
  for (std::thread& t : threads) t.join();
  ASSERT_THAT(this->store_->Flush(), IsOk());
  auto keyframes = this->store_->Keyframes(mission);
  ASSERT_THAT(keyframes, IsOk());
  EXPECT_EQ(keyframes->size(), size_t{kRobots * kPerRobot});
  auto poses = this->store_->Poses(mission);
  ASSERT_THAT(poses, IsOk());
  EXPECT_EQ(poses->size(), size_t{kRobots * kPerRobot});
  const StoreStats stats = this->store_->stats();
  EXPECT_EQ(stats.committed, stats.queued);
  EXPECT_EQ(stats.failed, 0u);
}

}  // namespace
}  // namespace cartomatic::gcs
