#include "shared/dds/dds_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <vector>

#include "shared/dds/dds_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsOk;
using ::testing::HasSubstr;
using testing::TestDomainId;
using testing::WaitUntil;

LaserScan Scan() {
  LaserScan scan;
  scan.angle_increment = 0.01;
  scan.range_min = 0.1;
  scan.range_max = 30;
  scan.ranges.assign(10, 1.0f);
  return scan;
}

TEST(DdsLoop, HandsOverValidSamplesAndDropsMalformedOnes) {
  auto sim = Participant::Create(TestDomainId());
  auto node = Participant::Create(TestDomainId());
  ASSERT_THAT(sim, IsOk());
  ASSERT_THAT(node, IsOk());
  QosOptions options;
  options.sensor_depth = 16;  // Keep every test sample.
  auto sim_topic = Topic<cartomatic_msgs_LaserScan>::Create(*sim, options);
  auto node_topic = Topic<cartomatic_msgs_LaserScan>::Create(*node, options);
  ASSERT_THAT(sim_topic, IsOk());
  ASSERT_THAT(node_topic, IsOk());
  BytesCounter bytes;
  auto writer = Writer<cartomatic_msgs_LaserScan>::Create(*sim, *sim_topic, options, &bytes);
  auto reader = Reader<cartomatic_msgs_LaserScan>::Create(*node, *node_topic, options);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT(reader, IsOk());

  DropCounter drops;
  DdsLoopOptions loop_options;
  loop_options.limits.max_robots = 3;
  auto loop = DdsLoop::Create(*node, &drops, loop_options);
  ASSERT_THAT(loop, IsOk());
  std::mutex mu;
  std::vector<RobotSample<LaserScan>> received;
  ASSERT_THAT((*loop)->Subscribe(&*reader,
                                 [&](RobotSample<LaserScan> scan) {
                                   std::lock_guard<std::mutex> lock(mu);
                                   received.push_back(std::move(scan));
                                 }),
              IsOk());
  (*loop)->Start();
  ASSERT_TRUE(WaitUntil([&] { return writer->MatchedReaders() == 1; }));

  LaserScan nan_scan = Scan();
  nan_scan.ranges[4] = std::nanf("");
  LaserScan empty = Scan();
  empty.ranges.clear();
  ASSERT_THAT(writer->Write(ToMessage(1, nan_scan)), IsOk());
  ASSERT_THAT(writer->Write(ToMessage(2, empty)), IsOk());
  ASSERT_THAT(writer->Write(ToMessage(9, Scan())), IsOk());  // Unknown robot.
  ASSERT_THAT(writer->Write(ToMessage(0, Scan())), IsOk());
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mu);
    return !received.empty() && drops.total() >= 3;
  }));
  (*loop)->Stop();
  ASSERT_EQ(received.size(), 1u);
  EXPECT_EQ(received[0].robot_id, 0);
  EXPECT_EQ(drops.count("cartomatic/LaserScan"), 3u);
  EXPECT_THAT(drops.Summary(), HasSubstr("unknown robot id 9 (fleet of 3)"));
  EXPECT_EQ(bytes.Of("cartomatic/LaserScan").samples, 4u);
}

TEST(DdsLoop, StopWakesABlockedWait) {
  auto p = Participant::Create(TestDomainId());
  ASSERT_THAT(p, IsOk());
  DdsLoopOptions options;
  options.wait_timeout = std::chrono::seconds(30);
  auto loop = DdsLoop::Create(*p, nullptr, options);
  ASSERT_THAT(loop, IsOk());
  (*loop)->Start();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // Let it block (not an assertion).
  const auto t0 = std::chrono::steady_clock::now();
  (*loop)->Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
  EXPECT_FALSE((*loop)->running());
}

TEST(DdsLoop, HandlerThatThrowsIsCountedNotFatal) {
  auto p = Participant::Create(TestDomainId());
  ASSERT_THAT(p, IsOk());
  auto topic = Topic<cartomatic_msgs_SimClock>::Create(*p);
  ASSERT_THAT(topic, IsOk());
  auto writer = Writer<cartomatic_msgs_SimClock>::Create(*p, *topic);
  auto reader = Reader<cartomatic_msgs_SimClock>::Create(*p, *topic);
  ASSERT_THAT(writer, IsOk());
  ASSERT_THAT(reader, IsOk());
  DropCounter drops;
  auto loop = DdsLoop::Create(*p, &drops);
  ASSERT_THAT(loop, IsOk());
  ASSERT_THAT((*loop)->Subscribe(&*reader, [](SimClockState) { throw std::runtime_error("boom"); }),
              IsOk());
  ASSERT_TRUE(WaitUntil([&] { return writer->MatchedReaders() == 1; }));
  ASSERT_THAT(writer->Write(ToMessage(SimClockState{})), IsOk());
  // The owner runs the loop on its own thread here.
  ASSERT_TRUE(WaitUntil([&] {
    EXPECT_THAT((*loop)->RunOnce(std::chrono::milliseconds(50)), IsOk());
    return drops.total() == 1;
  }));
  EXPECT_THAT(drops.Summary(), HasSubstr("handler threw: boom"));
}

}  // namespace
}  // namespace cartomatic::dds
