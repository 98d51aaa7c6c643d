// Round trip of every topic between two participants through real DDS, and
// loans that do not leak (run under valgrind: docs/protocol.md).
#include "shared/dds/entities.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <optional>

#include "shared/dds/conversions.h"
#include "shared/dds/dds_test_util.h"
#include "shared/dds/participant.h"
#include "shared/testing/matchers.h"

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsNearly;
using ::cartomatic::testing::IsOk;
using testing::TestDomainId;
using testing::WaitUntil;

class TwoParticipants : public ::testing::Test {
 protected:
  void SetUp() override {
    auto a = Participant::Create(TestDomainId());
    auto b = Participant::Create(TestDomainId());
    ASSERT_THAT(a, IsOk());
    ASSERT_THAT(b, IsOk());
    a_.emplace(std::move(a).value());
    b_.emplace(std::move(b).value());
  }

  // Writes `sent` from a to b (again every 20 ms, since some topics are best
  // effort) and returns the first valid sample b receives, converted.
  template <typename T>
  auto RoundTrip(const Sample<T>& sent) -> decltype(FromMessage(sent.get(), MessageLimits{})) {
    auto topic_a = Topic<T>::Create(*a_);
    auto topic_b = Topic<T>::Create(*b_);
    EXPECT_THAT(topic_a, IsOk());
    EXPECT_THAT(topic_b, IsOk());
    auto writer = Writer<T>::Create(*a_, *topic_a, {}, &bytes_);
    auto reader = Reader<T>::Create(*b_, *topic_b);
    EXPECT_THAT(writer, IsOk());
    EXPECT_THAT(reader, IsOk());
    EXPECT_TRUE(WaitUntil([&] { return writer->MatchedReaders() == 1; }));
    std::optional<decltype(FromMessage(sent.get(), MessageLimits{}))> received;
    EXPECT_TRUE(WaitUntil([&] {
      EXPECT_THAT(writer->Write(sent), IsOk());
      auto samples = reader->Take();
      EXPECT_THAT(samples, IsOk());
      for (size_t i = 0; i < samples->size() && !received; ++i) {
        if (samples->info(i).valid_data) received = FromMessage(samples->data(i), MessageLimits{});
      }
      return received.has_value();
    }));
    if (!received) return InternalError("nothing received");
    return std::move(*received);
  }

  std::optional<Participant> a_;
  std::optional<Participant> b_;
  BytesCounter bytes_;
};

TEST_F(TwoParticipants, EveryTopicRoundTrips) {
  {
    auto r = RoundTrip(ToMessage(SimClockState{TimeFromSeconds(4), 2.0, false}));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->stamp, TimeFromSeconds(4));
    EXPECT_DOUBLE_EQ(r->speed_factor, 2.0);
  }
  {
    LaserScan scan;
    scan.stamp = TimeFromSeconds(1);
    scan.angle_min = -2.356;
    scan.angle_increment = 0.004363;
    scan.range_min = 0.1;
    scan.range_max = 30.0;
    scan.ranges.assign(1081, 5.5f);
    auto r = RoundTrip(ToMessage(2, scan));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->robot_id, 2);
    EXPECT_EQ(r->data.ranges, scan.ranges);
    EXPECT_GT(bytes_.Of("cartomatic/LaserScan").bytes, 1081u * 4u);
  }
  {
    TrackOdometry odo;
    odo.left_ticks = 1000;
    odo.right_speed = 0.2;
    auto r = RoundTrip(ToMessage(1, odo));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->data.left_ticks, 1000);
  }
  {
    BatteryState battery;
    battery.voltage = 23.5;
    auto r = RoundTrip(ToMessage(1, battery));
    ASSERT_THAT(r, IsOk());
    EXPECT_NEAR(r->data.voltage, 23.5, 1e-5);
  }
  {
    ProximityReading prox{Time(), 0.03, 3.0, {1.0f, 2.0f, 3.0f, 0.5f}, true};
    auto r = RoundTrip(ToMessage(1, prox));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->data.sonar_ranges, prox.sonar_ranges);
    EXPECT_TRUE(r->data.bumper_pressed);
  }
  {
    auto r = RoundTrip(ToMessage(3, TrackCommand{TimeFromSeconds(1), 0.25, -0.25}));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->robot_id, 3);
    EXPECT_DOUBLE_EQ(r->data.right_speed, -0.25);
  }
  {
    RobotStatus status;
    status.robot = 4;
    status.pose = Pose2(1, 2, 0.5);
    status.mode = RobotMode::kExploring;
    status.path = {Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4)};
    status.detail = "ok";
    auto r = RoundTrip(ToMessage(status));
    ASSERT_THAT(r, IsOk());
    EXPECT_THAT(r->pose, IsNearly(status.pose, 1e-12));
    EXPECT_EQ(r->path, status.path);
    EXPECT_EQ(r->detail, "ok");
  }
  {
    MapTile tile;
    tile.key = TileKey{2, -1};
    tile.version = 5;
    tile.cells.fill(kUnknownCell);
    tile.cells[100] = 0;
    auto r = RoundTrip(ToMessage(1, tile));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->data.key, tile.key);
    EXPECT_EQ(r->data.cells, tile.cells);
    // Compressed on the wire: far below the 4096-byte raw tile.
    EXPECT_LT(bytes_.Of("cartomatic/MapTile").bytes, 200u);
  }
  {
    Keyframe kf;
    kf.seq = 7;
    kf.pose = Pose2(1, 1, 1);
    kf.scan.angle_increment = 0.01;
    kf.scan.range_min = 0.1;
    kf.scan.range_max = 30;
    kf.scan.ranges.assign(100, 2.0f);
    auto r = RoundTrip(ToMessage(1, kf));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->data.seq, 7u);
    EXPECT_EQ(r->data.scan.ranges.size(), 100u);
  }
  {
    MissionCommand cmd;
    cmd.mission_id = 3;
    cmd.strategy = "minpos";
    auto r = RoundTrip(ToMessage(cmd));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->mission_id, 3u);
    EXPECT_EQ(r->strategy, "minpos");
  }
  {
    auto r = RoundTrip(ToMessage(1, StampedPose{TimeFromSeconds(2), Pose2(5, 6, -1)}));
    ASSERT_THAT(r, IsOk());
    EXPECT_THAT(r->data.pose, IsNearly(Pose2(5, 6, -1), 1e-12));
  }
}

TEST_F(TwoParticipants, DisposeArrivesAsInvalidSampleWithKey) {
  auto topic_a = Topic<cartomatic_msgs_TrackCommand>::Create(*a_);
  auto topic_b = Topic<cartomatic_msgs_TrackCommand>::Create(*b_);
  ASSERT_THAT(topic_a, IsOk());
  ASSERT_THAT(topic_b, IsOk());
  auto writer = Writer<cartomatic_msgs_TrackCommand>::Create(*a_, *topic_a);
  auto reader = Reader<cartomatic_msgs_TrackCommand>::Create(*b_, *topic_b);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT(reader, IsOk());
  ASSERT_TRUE(WaitUntil([&] { return reader->MatchedWriters() == 1; }));
  const auto cmd = ToMessage(6, TrackCommand{});
  ASSERT_THAT(writer->Write(cmd), IsOk());
  ASSERT_THAT(writer->Dispose(cmd.get()), IsOk());
  std::optional<int> disposed_robot;
  ASSERT_TRUE(WaitUntil([&] {
    auto samples = reader->Take();
    for (size_t i = 0; i < samples->size(); ++i) {
      const SampleInfo info = samples->info(i);
      // Invalid (key-only) sample, or riding on the untaken valid one.
      if (info.instance_state == InstanceState::kDisposed) {
        disposed_robot = samples->data(i).robot_id;
      }
    }
    return disposed_robot.has_value();
  }));
  EXPECT_EQ(*disposed_robot, 6);
}

// Many large samples through loans and owned samples: valgrind reports no
// leak (ctest -T memcheck, or valgrind --leak-check=full on this test).
TEST_F(TwoParticipants, ManySamplesDoNotLeak) {
  auto topic_a = Topic<cartomatic_msgs_LaserScan>::Create(*a_);
  auto topic_b = Topic<cartomatic_msgs_LaserScan>::Create(*b_);
  ASSERT_THAT(topic_a, IsOk());
  ASSERT_THAT(topic_b, IsOk());
  QosOptions deep;
  deep.sensor_depth = 1000;  // Keep everything the test writes.
  auto writer = Writer<cartomatic_msgs_LaserScan>::Create(*a_, *topic_a, deep);
  auto reader = Reader<cartomatic_msgs_LaserScan>::Create(*b_, *topic_b, deep);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT(reader, IsOk());
  ASSERT_TRUE(WaitUntil([&] { return writer->MatchedReaders() == 1; }));
  LaserScan scan;
  scan.angle_increment = 0.004;
  scan.range_min = 0.1;
  scan.range_max = 30;
  size_t received = 0;
  constexpr int kSamples = 500;
  for (int i = 0; i < kSamples; ++i) {
    scan.ranges.assign(500 + i % 700, static_cast<float>(i % 30));
    Sample<cartomatic_msgs_LaserScan> msg = ToMessage(i % 4, scan);
    Sample<cartomatic_msgs_LaserScan> moved = std::move(msg);  // Moves own once.
    ASSERT_THAT(writer->Write(moved), IsOk());
    if (i % 50 == 0) {
      auto samples = reader->Take(16);
      ASSERT_THAT(samples, IsOk());
      received += samples->size();
    }
  }
  EXPECT_TRUE(WaitUntil([&] {
    auto samples = reader->Take(64);
    received += samples->size();
    return samples->empty() && received > 0;
  }));
  EXPECT_GT(received, 0u);
}

TEST(Participant, RejectsOutOfRangeDomainAndBadEnvironment) {
  EXPECT_THAT(Participant::Create(kMaxDomainId + 1),
              ::cartomatic::testing::StatusIs(StatusCode::kInvalidArgument,
                                              ::testing::HasSubstr("233 is out of 0..232")));
  setenv("CARTOMATIC_DDS_DOMAIN", "12x", 1);
  EXPECT_FALSE(DomainIdFromEnvironment().ok());
  setenv("CARTOMATIC_DDS_DOMAIN", "17", 1);
  EXPECT_EQ(*DomainIdFromEnvironment(), 17u);
  setenv("CARTOMATIC_DDS_DOMAIN", "232", 1);
  EXPECT_EQ(*DomainIdFromEnvironment(), 232u);
  setenv("CARTOMATIC_DDS_DOMAIN", "233", 1);
  EXPECT_THAT(DomainIdFromEnvironment(),
              ::cartomatic::testing::StatusIs(StatusCode::kInvalidArgument,
                                              ::testing::HasSubstr("in 0..232")));
  setenv("CARTOMATIC_DDS_DOMAIN", "-1", 1);
  EXPECT_FALSE(DomainIdFromEnvironment().ok());
  unsetenv("CARTOMATIC_DDS_DOMAIN");
  EXPECT_EQ(*DomainIdFromEnvironment(), 0u);
}

TEST(Participant, ConfigComesFromExactlyOneSource) {
  unsetenv("CYCLONEDDS_URI");
  ParticipantOptions options;
  DomainConfigSource config = DomainConfig(options);
  EXPECT_EQ(config.source, "loopback");
  EXPECT_THAT(config.config,
              ::testing::HasSubstr("<NetworkInterface name=\"lo\" multicast=\"true\"/>"));
  EXPECT_THAT(config.config,
              ::testing::HasSubstr("<SharedMemory><Enable>false</Enable></SharedMemory>"));
  setenv("CYCLONEDDS_URI", "file:///tmp/a.xml", 1);
  EXPECT_EQ(DomainConfig(options).config, "file:///tmp/a.xml");
  options.config_file = "/etc/x.xml";
  EXPECT_EQ(DomainConfig(options).config, "file:///etc/x.xml");
  unsetenv("CYCLONEDDS_URI");
  options = ParticipantOptions{};
  options.loopback = false;
  EXPECT_EQ(DomainConfig(options).config, "");
}

TEST(Participant, DeployConfigFileWorks) {
  ParticipantOptions options;
  options.config_file = CARTOMATIC_DEPLOY_CYCLONEDDS_XML;
  // A domain of its own: this one must be created with the file.
  auto p = Participant::Create(TestDomainId() + 10, options);
  ASSERT_THAT(p, IsOk());
  auto topic = Topic<cartomatic_msgs_SimClock>::Create(*p);
  EXPECT_THAT(topic, IsOk());
}

// The limit comes from Cyclone (harden5, issue 18 §3): the first id past
// kMaxDomainId is refused by Cyclone itself (its discovery port would pass
// 65535), so the project's limit is not tighter than Cyclone's by accident.
// Only the refused id is created here: the accepted edge (232) is checked by
// the port arithmetic, without joining a domain no test owns.
TEST(Participant, TheDomainLimitIsCyclones) {
  EXPECT_LE(kCyclonePortBase + kCycloneDomainGain * kMaxDomainId + kCycloneMulticastOffset, 65535u);
  EXPECT_GT(kCyclonePortBase + kCycloneDomainGain * (kMaxDomainId + 1), 65535u);
  const std::string xml =
      "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\" "
      "multicast=\"true\"/></Interfaces></General></Domain></CycloneDDS>";
  const dds_entity_t domain = dds_create_domain(kMaxDomainId + 1, xml.c_str());
  EXPECT_LT(domain, 0) << "Cyclone now accepts domain " << kMaxDomainId + 1;
  if (domain > 0) dds_delete(domain);
}

}  // namespace
}  // namespace cartomatic::dds
