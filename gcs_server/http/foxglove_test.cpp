// The Foxglove protocol's messages, the hub's advertise/latest rules and the
// write queue's bounds, socket-free (the real client is tests/e2e/foxglove_e2e.mjs).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcs_server/http/foxglove_hub.h"
#include "gcs_server/http/foxglove_output.h"
#include "gcs_server/http/foxglove_protocol.h"
#include "gcs_server/http/foxglove_write_queue.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

std::shared_ptr<const std::string> Text(std::string s) {
  return std::make_shared<const std::string>(std::move(s));
}

TEST(FoxgloveProtocolTest, MessageDataFrameIsOpcodeIdTimestampPayload) {
  const std::string frame = MessageDataFrame(0x01020304u, 0x1122334455667788ull, "{}");
  ASSERT_EQ(frame.size(), 15u);
  EXPECT_EQ(static_cast<uint8_t>(frame[0]), 0x01);
  EXPECT_EQ(static_cast<uint8_t>(frame[1]), 0x04);  // Little-endian id.
  EXPECT_EQ(static_cast<uint8_t>(frame[4]), 0x01);
  EXPECT_EQ(static_cast<uint8_t>(frame[5]), 0x88);  // Little-endian timestamp.
  EXPECT_EQ(static_cast<uint8_t>(frame[12]), 0x11);
  EXPECT_EQ(frame.substr(13), "{}");
}

TEST(FoxgloveProtocolTest, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
}

TEST(FoxgloveProtocolTest, ParsesSubscribeAndUnsubscribe) {
  auto sub = ParseFoxgloveClientMessage(
      R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":3},{"id":8,"channelId":4}]})");
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  const auto& s = std::get<FoxgloveSubscribe>(*sub);
  ASSERT_EQ(s.subscriptions.size(), 2u);
  EXPECT_EQ(s.subscriptions[1].subscription, 8u);
  EXPECT_EQ(s.subscriptions[1].channel, 4u);
  auto unsub = ParseFoxgloveClientMessage(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  ASSERT_TRUE(unsub.ok());
  EXPECT_EQ(std::get<FoxgloveUnsubscribe>(*unsub).subscriptions, std::vector<uint32_t>{7});
}

TEST(FoxgloveProtocolTest, RefusesBadMessagesNamingTheProblem) {
  auto expect_error = [](std::string_view text, std::string_view needle) {
    auto r = ParseFoxgloveClientMessage(text);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_THAT(r.status().message(), ::testing::HasSubstr(std::string(needle))) << text;
  };
  expect_error("{", "malformed JSON");
  expect_error("[]", "JSON object");
  expect_error(R"({"op":"advertise"})", "not supported");
  expect_error(R"({"op":"subscribe"})", "'subscriptions'");
  expect_error(R"({"op":"subscribe","subscriptions":[{"id":1}]})", "'channelId'");
  expect_error(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", "'id'");
  expect_error(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})",
               "32 bits");
  expect_error(R"({"op":"unsubscribe","subscriptionIds":["a"]})", "32-bit");
}

TEST(FoxgloveProtocolTest, PoseIsAQuaternionAboutZInTheMapFrame) {
  RobotStatus status;
  status.robot = 2;
  status.stamp = TimeFromSeconds(12.25);
  status.pose = Pose2(1.5, -2.0, M_PI / 2);
  const json pose = json::parse(PoseInFrameJson(status));
  EXPECT_EQ(pose["frame_id"], "map");
  EXPECT_EQ(pose["timestamp"]["sec"], 12);
  EXPECT_EQ(pose["timestamp"]["nsec"], 250000000);
  EXPECT_DOUBLE_EQ(pose["pose"]["position"]["x"].get<double>(), 1.5);
  EXPECT_NEAR(pose["pose"]["orientation"]["z"].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(pose["pose"]["orientation"]["w"].get<double>(), std::sqrt(0.5), 1e-12);
}

TEST(FoxgloveProtocolTest, TileGridPlacesTheTileAndEncodesItsCells) {
  mapping::VersionedTile tile;
  tile.tile.key = {2, -1};
  tile.tile.resolution = 0.05;
  tile.tile.cells.fill(255);
  tile.tile.cells[0] = 0;
  tile.tile.cells[1] = 100;
  tile.t = 3.0;
  const json grid = json::parse(TileGridJson(tile));
  EXPECT_EQ(grid["column_count"], 64);
  EXPECT_EQ(grid["row_stride"], 64);
  EXPECT_EQ(grid["fields"][0]["type"], 1);
  EXPECT_NEAR(grid["pose"]["position"]["x"].get<double>(), 6.4, 1e-9);
  EXPECT_NEAR(grid["pose"]["position"]["y"].get<double>(), -3.2, 1e-9);
  const std::string data = grid["data"];
  EXPECT_EQ(data.size(), 4096u / 3 * 4 + 4);  // 4096 bytes, padded.
  EXPECT_EQ(data.substr(0, 4), Base64(std::string("\x00\x64\xff", 3)));
}

TEST(FoxgloveProtocolTest, AdvertiseCarriesEachChannelsSchema) {
  const json ad = json::parse(AdvertiseJson({{3, "/robot0/scan", "foxglove.LaserScan"}}));
  EXPECT_EQ(ad["op"], "advertise");
  ASSERT_EQ(ad["channels"].size(), 1u);
  EXPECT_EQ(ad["channels"][0]["encoding"], "json");
  const json schema = json::parse(ad["channels"][0]["schema"].get<std::string>());
  EXPECT_TRUE(schema["properties"].contains("ranges"));
  for (const char* name : {"foxglove.PoseInFrame", "foxglove.PosesInFrame", "foxglove.Grid",
                           "foxglove.Log", "cartomatic.RobotState", "cartomatic.FleetState"}) {
    EXPECT_FALSE(json::parse(FoxgloveSchema(name)).is_discarded()) << name;
  }
}

class RecordingSink : public FoxgloveSink {
 public:
  void DeliverAdvertise(std::shared_ptr<const std::string> text) override {
    advertised.push_back(*text);
  }
  void DeliverMessage(const FoxgloveMessage& m) override { messages.push_back(m); }
  bool Wants(uint32_t channel) const override {
    return only != 0 ? channel == only : channel != unwanted;
  }
  uint32_t unwanted = 0;
  uint32_t only = 0;  // Non-zero: the one channel wanted.
  std::vector<std::string> advertised;
  std::vector<FoxgloveMessage> messages;
};

TEST(FoxgloveHubTest, AdvertisesANewTopicOnceAndKeepsItsLatestMessage) {
  FoxgloveHub hub;
  auto sink = std::make_shared<RecordingSink>();
  EXPECT_TRUE(hub.Join(sink).advertise.empty());
  hub.Publish("/a", "foxglove.Log", 1, "one");
  hub.Publish("/a", "foxglove.Log", 2, "two");
  hub.Publish("/b", "foxglove.Grid", 3, "three");
  EXPECT_EQ(sink->advertised.size(), 2u);
  ASSERT_EQ(sink->messages.size(), 3u);
  EXPECT_EQ(sink->messages[0].channel, sink->messages[1].channel);
  EXPECT_NE(sink->messages[0].channel, sink->messages[2].channel);
  ASSERT_TRUE(hub.Latest(sink->messages[0].channel).has_value());
  EXPECT_EQ(*hub.Latest(sink->messages[0].channel)->payload, "two");
  // A later session is told every channel at once.
  auto late = std::make_shared<RecordingSink>();
  EXPECT_EQ(json::parse(hub.Join(late).advertise)["channels"].size(), 2u);
  EXPECT_EQ(hub.session_count(), 2u);
  sink.reset();
  EXPECT_EQ(hub.session_count(), 1u);
  // A session gets only the channels it subscribes to.
  late->unwanted = late->messages.empty() ? 1 : 0;
  hub.Publish("/a", "foxglove.Log", 4, "four");
  EXPECT_TRUE(late->messages.empty());
}

TEST(FoxgloveOutputTest, AMapUpdateSendsOnlyTheChangedTiles) {
  FoxgloveHub hub;
  FoxgloveOutput output(hub);
  auto sink = std::make_shared<RecordingSink>();
  hub.Join(sink);
  TileBatch batch(2);
  batch[0].tile.key = {0, 0};
  batch[0].tile.version = 1;
  batch[1].tile.key = {1, 0};
  batch[1].tile.version = 2;
  output.PublishTiles(1, batch);
  batch[1].tile.version = 3;
  output.PublishTiles(1, TileBatch{batch[1]});
  EXPECT_EQ(hub.Channels().size(), 2u);
  ASSERT_EQ(sink->messages.size(), 3u);
  // One tile's message: 4096 cells in base64 plus the Grid's fields.
  EXPECT_LT(sink->messages[2].payload->size(), 6000u);
}

// The station hands out its tile batches outside its lock from several
// threads, so a batch can arrive after a newer one holding the same tile. The
// channel's latest (what a subscriber gets, and what stays once the map stops
// changing) must be the newest version; before, it was whichever came last.
TEST(FoxgloveOutputTest, AnOvertakenOlderTileIsNotPublished) {
  FoxgloveHub hub;
  FoxgloveOutput output(hub);
  auto sink = std::make_shared<RecordingSink>();
  hub.Join(sink);
  mapping::VersionedTile newer;
  newer.tile.key = {2, 3};
  newer.tile.version = 8;
  newer.tile.cells.fill(100);
  mapping::VersionedTile older = newer;
  older.tile.version = 7;
  older.tile.cells.fill(0);
  output.PublishTiles(4, TileBatch{newer});
  output.PublishTiles(4, TileBatch{older});
  ASSERT_EQ(sink->messages.size(), 1u);
  const std::optional<FoxgloveMessage> latest = hub.Latest(sink->messages[0].channel);
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(*latest->payload, *sink->messages[0].payload);
  // The next mission's map starts its versions again: not held against it.
  older.tile.version = 1;
  output.PublishTiles(5, TileBatch{older});
  EXPECT_EQ(sink->messages.size(), 2u);
}

std::vector<std::string> Drain(FoxgloveWriteQueue& queue) {
  std::vector<std::string> sent;
  while (const auto* frame = queue.StartWrite()) {
    sent.push_back(*frame->data);
    queue.FinishWrite();
  }
  return sent;
}

TEST(FoxgloveWriteQueueTest, ANewerMessageOfASubscriptionReplacesTheWaitingOne) {
  FoxgloveWriteQueue queue(4);
  ASSERT_TRUE(queue.Push(Text("a1"), true, 1, true));
  ASSERT_NE(queue.StartWrite(), nullptr);  // a1 in flight: never touched.
  ASSERT_TRUE(queue.Push(Text("a2"), true, 1, true));
  ASSERT_TRUE(queue.Push(Text("b1"), true, 2, true));
  ASSERT_TRUE(queue.Push(Text("a3"), true, 1, true));
  queue.FinishWrite();
  EXPECT_THAT(Drain(queue), ::testing::ElementsAre("a3", "b1"));
}

TEST(FoxgloveWriteQueueTest, RefusesBeyondTheLimitButNotSnapshots) {
  FoxgloveWriteQueue queue(2);
  ASSERT_TRUE(queue.Push(Text("e1"), false, 0, true));
  ASSERT_TRUE(queue.Push(Text("e2"), false, 0, true));
  EXPECT_FALSE(queue.Push(Text("e3"), false, 0, true));
  EXPECT_TRUE(queue.Push(Text("snap"), true, 0, false));
  EXPECT_TRUE(queue.Push(Text("e2'"), false, 0, false));
  queue.DropKey(0);  // Key 0 is "never coalesced": DropKey(0) drops the unkeyed frames.
  EXPECT_EQ(queue.counted(), 0u);
  EXPECT_TRUE(Drain(queue).empty());
}

// Issue 19 leftovers (interop2): a message's payload is serialised once and
// shared by every subscriber; each queued frame holds only its 13-byte header.
TEST(FoxgloveWriteQueueTest, SubscribersShareOnePayloadBufferWithTheirOwnHeaders) {
  const auto payload = Text(R"({"t":1})");
  FoxgloveWriteQueue a(4);
  FoxgloveWriteQueue b(4);
  ASSERT_TRUE(a.Push(payload, true, 1, true, MessageDataHeader(7, 99)));
  ASSERT_TRUE(b.Push(payload, true, 1, true, MessageDataHeader(8, 99)));
  const FoxgloveWriteQueue::Frame* fa = a.StartWrite();
  const FoxgloveWriteQueue::Frame* fb = b.StartWrite();
  ASSERT_NE(fa, nullptr);
  ASSERT_NE(fb, nullptr);
  EXPECT_EQ(fa->data.get(), fb->data.get());  // One buffer, no per-client copy.
  EXPECT_EQ(payload.use_count(), 3);
  // Header + payload is exactly the frame MessageDataFrame builds.
  EXPECT_EQ(fa->header + *fa->data, MessageDataFrame(7, 99, R"({"t":1})"));
  EXPECT_EQ(fb->header + *fb->data, MessageDataFrame(8, 99, R"({"t":1})"));
  // A newer message replacing a waiting one brings its own header.
  ASSERT_TRUE(a.Push(Text("{}"), true, 1, true, MessageDataHeader(7, 100)));
  ASSERT_TRUE(a.Push(Text("[]"), true, 1, true, MessageDataHeader(7, 101)));
  a.FinishWrite();
  const FoxgloveWriteQueue::Frame* next = a.StartWrite();
  ASSERT_NE(next, nullptr);
  EXPECT_EQ(next->header + *next->data, MessageDataFrame(7, 101, "[]"));
  EXPECT_EQ(a.size(), 1u);
}

// The scan's ranges are written as text, not as JSON values: the same numbers
// (mm), null for a no-return, every other field as before.
TEST(FoxgloveProtocolTest, LaserScanJsonRangesAreMillimetresAndNullForNoReturn) {
  Keyframe k;
  k.stamp = TimeFromSeconds(12.5);
  k.pose = Pose2(1.0, 2.0, 0.5);
  k.scan.angle_min = -1.0f;
  k.scan.angle_increment = 0.5f;
  k.scan.range_min = 0.05f;
  k.scan.range_max = 30.0f;
  k.scan.ranges = {1.2344f, 0.5f, 3.0f, 30.0f, 0.01f, 29.9996f, 0.0504f, 12.3456f};
  const json j = json::parse(LaserScanJson(0, k));
  ASSERT_TRUE(j["ranges"].is_array());
  const std::vector<json> expected = {1.234, 0.5, 3.0, nullptr, nullptr, 30.0, 0.05, 12.346};
  ASSERT_EQ(j["ranges"].size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    if (expected[i].is_null()) {
      EXPECT_TRUE(j["ranges"][i].is_null()) << i;
    } else {
      EXPECT_NEAR(j["ranges"][i].get<double>(), expected[i].get<double>(), 1e-9) << i;
    }
  }
  EXPECT_EQ(j["frame_id"], "map");
  EXPECT_NEAR(j["start_angle"].get<double>(), -1.0, 1e-6);
  EXPECT_NEAR(j["end_angle"].get<double>(), 2.5, 1e-6);
  EXPECT_TRUE(j["intensities"].is_array());
  EXPECT_EQ(j["timestamp"]["sec"], 12);
  EXPECT_NEAR(j["pose"]["position"]["x"].get<double>(), 1.0, 1e-9);
}

// Issue 17 (speed): no JSON at the station's 50 Hz fleet rate for nobody; the
// channels and a latest message are still there for a client that joins, and
// with a session every fleet goes out.
TEST(FoxgloveOutputTest, WithoutASessionTheFleetIsRefreshedAtTheIdleRateOnly) {
  FoxgloveHub hub;
  FoxgloveOutput output(hub);
  FleetState fleet;
  fleet.robots.resize(1);
  fleet.robots[0].status.robot = 0;
  for (int i = 0; i < 50; ++i) output.PublishFleet(fleet);  // Well under a second.
  const std::vector<FoxgloveChannel> channels = hub.Channels();
  ASSERT_EQ(channels.size(), 4u);  // /robot0/pose, path, state and /fleet.
  for (const FoxgloveChannel& c : channels) EXPECT_TRUE(hub.Latest(c.id).has_value()) << c.topic;
  auto sink = std::make_shared<RecordingSink>();
  hub.Join(sink);
  for (int i = 0; i < 3; ++i) output.PublishFleet(fleet);
  EXPECT_EQ(sink->messages.size(), 3u * 4u);
}

// fox6: the fleet's channels carry the fleet state's time in their header;
// with a session subscribed to /fleet only, /fleet goes out at every fleet
// state and the robots' channels (nobody's) are serialised at the idle rate.
TEST(FoxgloveOutputTest, UnsubscribedChannelsAreRefreshedAtTheIdleRateOnly) {
  FoxgloveHub hub;
  FoxgloveOutput output(hub);
  auto sink = std::make_shared<RecordingSink>();
  hub.Join(sink);
  FleetState fleet;
  fleet.robots.resize(2);
  fleet.robots[0].status.robot = 0;
  fleet.robots[1].status.robot = 1;
  fleet.wall = Time(Duration(5));  // 5 us of the station clock.
  output.PublishFleet(fleet);
  ASSERT_EQ(sink->messages.size(), 7u);  // /fleet, then 3 channels a robot.
  EXPECT_EQ(sink->messages[0].log_time_ns, 5000u);
  uint32_t fleet_channel = sink->messages[0].channel;
  uint32_t path_channel = 0;
  for (const FoxgloveChannel& c : hub.Channels()) {
    if (c.topic == "/fleet") {
      EXPECT_EQ(c.id, fleet_channel);
    }
    if (c.topic == "/robot1/path") path_channel = c.id;
  }
  ASSERT_NE(path_channel, 0u);
  sink->only = fleet_channel;
  for (int i = 0; i < 10; ++i) {  // Well under a second.
    fleet.wall = Time(Duration(100 + i));
    output.PublishFleet(fleet);
  }
  ASSERT_EQ(sink->messages.size(), 17u);
  EXPECT_EQ(sink->messages.back().log_time_ns, 109000u);
  // The path's latest: its first unsubscribed refresh (the 1st of the 10),
  // none after it.
  ASSERT_TRUE(hub.Latest(path_channel).has_value());
  EXPECT_EQ(hub.Latest(path_channel)->log_time_ns, 100000u);
  EXPECT_EQ(hub.Latest(fleet_channel)->log_time_ns, 109000u);
}

}  // namespace
}  // namespace cartomatic::gcs
