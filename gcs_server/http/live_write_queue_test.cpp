#include "gcs_server/http/live_write_queue.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace cartomatic::gcs {
namespace {

using ::testing::ElementsAre;

std::shared_ptr<const std::string> Text(std::string s) {
  return std::make_shared<const std::string>(std::move(s));
}

// What the client would receive if the socket wrote everything now: "t:" text, "b:" binary.
std::vector<std::string> Drain(LiveWriteQueue& queue) {
  std::vector<std::string> sent;
  while (const LiveWriteQueue::Frame* frame = queue.StartWrite()) {
    sent.push_back((frame->binary ? "b:" : "t:") + *frame->data);
    queue.FinishWrite();
  }
  return sent;
}

TEST(LiveWriteQueueTest, OneFrameInFlightAtATimeInOrder) {
  LiveWriteQueue queue(8);
  ASSERT_TRUE(queue.PushLive(Text("event 1"), false));
  ASSERT_TRUE(queue.PushLive(Text("tile"), true));
  const LiveWriteQueue::Frame* first = queue.StartWrite();
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(*first->data, "event 1");
  EXPECT_TRUE(queue.writing());
  EXPECT_EQ(queue.StartWrite(), nullptr) << "a second write while one is in flight";
  queue.FinishWrite();
  EXPECT_THAT(Drain(queue), ElementsAre("b:tile"));
  EXPECT_TRUE(queue.empty());
  EXPECT_EQ(queue.StartWrite(), nullptr);
}

TEST(LiveWriteQueueTest, SlowClientGetsOnlyTheNewestWaitingFleetFrame) {
  LiveWriteQueue queue(8);
  queue.PushFleet(Text("fleet 1"));
  ASSERT_NE(queue.StartWrite(), nullptr);  // fleet 1 is on the wire and cannot change.
  queue.PushFleet(Text("fleet 2"));
  ASSERT_TRUE(queue.PushLive(Text("event"), false));
  queue.PushFleet(Text("fleet 3"));
  queue.PushFleet(Text("fleet 4"));
  queue.FinishWrite();
  // The newest state takes the place of the oldest waiting one, ahead of the event.
  EXPECT_THAT(Drain(queue), ElementsAre("t:fleet 4", "t:event"));
}

TEST(LiveWriteQueueTest, LiveFramesAreBoundedNeverDropped) {
  LiveWriteQueue queue(2);
  ASSERT_TRUE(queue.PushLive(Text("a"), false));
  ASSERT_TRUE(queue.PushLive(Text("b"), true));
  EXPECT_FALSE(queue.PushLive(Text("c"), false));
  EXPECT_EQ(queue.live_queued(), 2u);
  // Fleet frames are not counted (coalesced: the client is slow, not
  // broken); a snapshot's texts are (issue 18), its tiles only in bytes.
  queue.PushFleet(Text("fleet"));
  EXPECT_FALSE(queue.PushSnapshot(Text("hello"), false));
  EXPECT_TRUE(queue.PushSnapshot(Text("tile"), true));
  ASSERT_NE(queue.StartWrite(), nullptr);
  EXPECT_FALSE(queue.PushLive(Text("c"), false)) << "the frame in flight still counts";
  queue.FinishWrite();
  EXPECT_TRUE(queue.PushLive(Text("c"), false));
  EXPECT_THAT(Drain(queue), ElementsAre("b:b", "t:fleet", "b:tile", "t:c"));
  EXPECT_EQ(queue.live_queued(), 0u);
}

TEST(LiveWriteQueueTest, ResubscribingDropsWaitingTilesAndFleetButNotTexts) {
  LiveWriteQueue queue(4);
  ASSERT_TRUE(queue.PushLive(Text("tile 1"), true));
  ASSERT_TRUE(queue.PushLive(Text("tile 2"), true));
  queue.PushFleet(Text("fleet"));
  ASSERT_TRUE(queue.PushLive(Text("event"), false));
  ASSERT_NE(queue.StartWrite(), nullptr);  // tile 1 is on the wire.
  queue.DropSuperseded();
  EXPECT_EQ(queue.live_queued(), 2u) << "tile 1 in flight and the event";
  ASSERT_TRUE(queue.PushLive(Text("error"), false));
  ASSERT_TRUE(queue.PushSnapshot(Text("hello"), false));
  ASSERT_TRUE(queue.PushSnapshot(Text("tile 2 again"), true));
  queue.FinishWrite();
  EXPECT_THAT(Drain(queue), ElementsAre("t:event", "t:error", "t:hello", "b:tile 2 again"));
}

// Issue 18: every frame counts in bytes, so neither repeated snapshots nor
// large frames can grow a non-reading client's queue without bound.
TEST(LiveWriteQueueTest, EveryFrameCountsAgainstTheByteLimit) {
  LiveWriteQueue queue(100, 10);
  ASSERT_TRUE(queue.PushSnapshot(Text("hello"), false));
  ASSERT_TRUE(queue.PushSnapshot(Text("tile"), true));
  EXPECT_EQ(queue.bytes_queued(), 9u);
  EXPECT_FALSE(queue.PushSnapshot(Text("tile 2"), true));
  EXPECT_FALSE(queue.PushLive(Text("ev"), false));
  queue.PushFleet(Text("f"));  // Coalesced, counted in bytes.
  EXPECT_EQ(queue.bytes_queued(), 10u);
  queue.PushFleet(Text("g"));
  EXPECT_EQ(queue.bytes_queued(), 10u) << "the newer fleet frame replaced the older";
  ASSERT_NE(queue.StartWrite(), nullptr);
  queue.FinishWrite();
  EXPECT_EQ(queue.bytes_queued(), 5u);
  EXPECT_TRUE(queue.PushLive(Text("ev"), false));
  queue.DropWaiting();
  EXPECT_EQ(queue.bytes_queued(), 0u);
  EXPECT_EQ(queue.live_queued(), 0u);
}

TEST(LiveWriteQueueTest, DropWaitingKeepsTheFrameInFlightUntilItFinishes) {
  LiveWriteQueue queue(4);
  ASSERT_TRUE(queue.PushLive(Text("a"), false));
  ASSERT_TRUE(queue.PushLive(Text("b"), false));
  const LiveWriteQueue::Frame* in_flight = queue.StartWrite();
  ASSERT_NE(in_flight, nullptr);
  queue.DropWaiting();
  EXPECT_EQ(*in_flight->data, "a") << "the socket may still read the buffer";
  EXPECT_EQ(queue.live_queued(), 1u);
  queue.FinishWrite();
  EXPECT_TRUE(queue.empty());
  EXPECT_EQ(queue.live_queued(), 0u);

  ASSERT_TRUE(queue.PushLive(Text("c"), false));
  queue.DropWaiting();
  EXPECT_TRUE(queue.empty());
}

}  // namespace
}  // namespace cartomatic::gcs
