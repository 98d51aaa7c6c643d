// The QoS behaviour the system relies on (docs/protocol.md).
#include "shared/dds/qos.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <vector>

#include "shared/dds/conversions.h"
#include "shared/dds/dds_test_util.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"
#include "shared/testing/matchers.h"

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsOk;
using testing::TestDomainId;
using testing::WaitUntil;

// Takes valid samples and converts them until `done` holds or 5 s pass.
template <typename T, typename Value, typename Done>
bool Collect(Reader<T>& reader, std::vector<Value>* out, Done done) {
  return WaitUntil([&] {
    auto samples = reader.Take();
    for (size_t i = 0; i < samples->size(); ++i) {
      if (!samples->info(i).valid_data) continue;
      auto v = FromMessage(samples->data(i), MessageLimits{});
      if (v.ok()) out->push_back(std::move(v).value());
    }
    return done();
  });
}

TEST(Qos, LateJoinerGetsLastRobotStateAndEveryMapTile) {
  auto writer_side = Participant::Create(TestDomainId());
  ASSERT_THAT(writer_side, IsOk());
  auto state_topic = Topic<cartomatic_msgs_RobotState>::Create(*writer_side);
  auto tile_topic = Topic<cartomatic_msgs_MapTile>::Create(*writer_side);
  ASSERT_THAT(state_topic, IsOk());
  ASSERT_THAT(tile_topic, IsOk());
  auto state_writer = Writer<cartomatic_msgs_RobotState>::Create(*writer_side, *state_topic);
  auto tile_writer = Writer<cartomatic_msgs_MapTile>::Create(*writer_side, *tile_topic);
  ASSERT_THAT(state_writer, IsOk());
  ASSERT_THAT(tile_writer, IsOk());

  RobotStatus status;
  status.robot = 1;
  status.detail = "first";
  ASSERT_THAT(state_writer->Write(ToMessage(status)), IsOk());
  status.detail = "second";
  ASSERT_THAT(state_writer->Write(ToMessage(status)), IsOk());
  MapTile tile;
  tile.cells.fill(kUnknownCell);
  for (int tx = 0; tx < 3; ++tx) {
    tile.key = TileKey{tx, 0};
    for (uint64_t version = 1; version <= 2; ++version) {
      tile.version = version;
      ASSERT_THAT(tile_writer->Write(ToMessage(1, tile)), IsOk());
    }
  }

  // The reader joins after everything was written.
  auto late = Participant::Create(TestDomainId());
  ASSERT_THAT(late, IsOk());
  auto late_state_topic = Topic<cartomatic_msgs_RobotState>::Create(*late);
  auto late_tile_topic = Topic<cartomatic_msgs_MapTile>::Create(*late);
  ASSERT_THAT(late_state_topic, IsOk());
  ASSERT_THAT(late_tile_topic, IsOk());
  auto state_reader = Reader<cartomatic_msgs_RobotState>::Create(*late, *late_state_topic);
  auto tile_reader = Reader<cartomatic_msgs_MapTile>::Create(*late, *late_tile_topic);
  ASSERT_THAT(state_reader, IsOk());
  ASSERT_THAT(tile_reader, IsOk());

  std::vector<RobotStatus> states;
  ASSERT_TRUE(Collect(*state_reader, &states, [&] { return !states.empty(); }));
  EXPECT_EQ(states.back().detail, "second");
  EXPECT_EQ(states.front().detail, "second");  // Keep last 1: never the stale one.

  std::vector<RobotSample<MapTile>> tiles;
  ASSERT_TRUE(Collect(*tile_reader, &tiles, [&] { return tiles.size() >= 3; }));
  std::map<int, uint64_t> versions;
  for (const auto& t : tiles) versions[t.data.key.tx] = t.data.version;
  EXPECT_EQ(versions, (std::map<int, uint64_t>{{0, 2}, {1, 2}, {2, 2}}));
}

TEST(Qos, LateJoinerGetsTheMissionsCommandHistoryInOrder) {
  auto gcs = Participant::Create(TestDomainId());
  ASSERT_THAT(gcs, IsOk());
  auto topic = Topic<cartomatic_msgs_MissionCommand>::Create(*gcs);
  ASSERT_THAT(topic, IsOk());
  auto writer = Writer<cartomatic_msgs_MissionCommand>::Create(*gcs, *topic);
  ASSERT_THAT(writer, IsOk());
  MissionCommand cmd;
  cmd.mission_id = 9;
  cmd.kind = MissionCommandKind::kStart;
  ASSERT_THAT(writer->Write(ToMessage(cmd)), IsOk());
  cmd.kind = MissionCommandKind::kStopRobot;
  cmd.robot = 2;
  ASSERT_THAT(writer->Write(ToMessage(cmd)), IsOk());

  auto node = Participant::Create(TestDomainId());
  ASSERT_THAT(node, IsOk());
  auto node_topic = Topic<cartomatic_msgs_MissionCommand>::Create(*node);
  ASSERT_THAT(node_topic, IsOk());
  auto reader = Reader<cartomatic_msgs_MissionCommand>::Create(*node, *node_topic);
  ASSERT_THAT(reader, IsOk());
  std::vector<MissionCommand> got;
  ASSERT_TRUE(Collect(*reader, &got, [&] { return got.size() >= 2; }));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].kind, MissionCommandKind::kStart);
  EXPECT_EQ(got[1].kind, MissionCommandKind::kStopRobot);
}

TEST(Qos, SilentTrackCommandWriterMissesTheDeadline) {
  QosOptions options;
  options.command_deadline = std::chrono::milliseconds(100);
  auto node = Participant::Create(TestDomainId());
  auto sim = Participant::Create(TestDomainId());
  ASSERT_THAT(node, IsOk());
  ASSERT_THAT(sim, IsOk());
  auto node_topic = Topic<cartomatic_msgs_TrackCommand>::Create(*node, options);
  auto sim_topic = Topic<cartomatic_msgs_TrackCommand>::Create(*sim, options);
  ASSERT_THAT(node_topic, IsOk());
  ASSERT_THAT(sim_topic, IsOk());
  auto writer = Writer<cartomatic_msgs_TrackCommand>::Create(*node, *node_topic, options);
  auto reader = Reader<cartomatic_msgs_TrackCommand>::Create(*sim, *sim_topic, options);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT(reader, IsOk());
  ASSERT_TRUE(WaitUntil([&] { return reader->MatchedWriters() == 1; }));
  ASSERT_THAT(writer->Write(ToMessage(2, TrackCommand{Time(), 0.3, 0.3})), IsOk());

  // No further command: the reader's deadline on robot 2's instance fires.
  std::optional<DeadlineMissed> missed;
  ASSERT_TRUE(WaitUntil([&] {
    auto st = reader->GetDeadlineMissed();
    if (st.ok() && st->total_count > 0) missed = *st;
    return missed.has_value();
  }));
  EXPECT_EQ(missed->robot_id, 2);
}

TEST(Qos, KeyframesAreKeptAllAndInOrder) {
  auto node = Participant::Create(TestDomainId());
  auto gcs = Participant::Create(TestDomainId());
  ASSERT_THAT(node, IsOk());
  ASSERT_THAT(gcs, IsOk());
  auto node_topic = Topic<cartomatic_msgs_Keyframe>::Create(*node);
  auto gcs_topic = Topic<cartomatic_msgs_Keyframe>::Create(*gcs);
  ASSERT_THAT(node_topic, IsOk());
  ASSERT_THAT(gcs_topic, IsOk());
  auto writer = Writer<cartomatic_msgs_Keyframe>::Create(*node, *node_topic);
  auto reader = Reader<cartomatic_msgs_Keyframe>::Create(*gcs, *gcs_topic);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT(reader, IsOk());
  ASSERT_TRUE(WaitUntil([&] { return writer->MatchedReaders() == 1; }));
  Keyframe kf;
  kf.scan.angle_increment = 0.01;
  kf.scan.range_min = 0.1;
  kf.scan.range_max = 30;
  kf.scan.ranges.assign(200, 3.0f);
  constexpr uint32_t kCount = 100;
  for (uint32_t seq = 0; seq < kCount; ++seq) {
    kf.seq = seq;
    ASSERT_THAT(writer->Write(ToMessage(1, kf)), IsOk());
  }
  std::vector<RobotSample<Keyframe>> got;
  ASSERT_TRUE(Collect(*reader, &got, [&] { return got.size() >= kCount; }));
  ASSERT_EQ(got.size(), kCount);
  for (uint32_t seq = 0; seq < kCount; ++seq) EXPECT_EQ(got[seq].data.seq, seq);
}

}  // namespace
}  // namespace cartomatic::dds
