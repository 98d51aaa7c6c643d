// The simulator's DDS adapter in-process against real Cyclone DDS: a fake node
// on its own thread answers each SimClock with a TrackCommand (lockstep), or
// stops answering, and reads the sensors the simulator publishes.
#include "robot/sim_dds/sim_dds_runner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>

#include "robot/sim/test_worlds.h"
#include "shared/dds/conversions.h"
#include "shared/dds/dds_test_util.h"
#include "shared/dds/endpoints.h"
#include "shared/testing/matchers.h"

namespace cartomatic::sim_dds {
namespace {

using ::cartomatic::testing::IsOk;

const uint32_t kDomain = dds::testing::TestDomainId();

// One robot in a 4 m x 4 m room, lockstep unless `speed` > 0.
LoadedScenario OneRobotRoom(double speed = 0.0) {
  LoadedScenario world;
  world.scenario.robots = 1;
  world.scenario.speed = speed;
  world.scenario.time_limit = std::chrono::seconds(60);
  world.occupancy = sim::testing::BoxRoom(4.0, 4.0, 0.05);
  world.starts = {Pose2(1.0, 2.0, 0.0)};
  world.source = "box room";
  return world;
}

// `lockstep_timeout`: generous, so that a loaded machine does not detach the fake node.
SimRunOptions Options(double seconds,
                      std::chrono::milliseconds lockstep_timeout = std::chrono::seconds(5)) {
  SimRunOptions options;
  options.domain_id = kDomain;
  options.duration = FromSeconds(seconds);
  options.lockstep_timeout = lockstep_timeout;
  options.attach_timeout = std::chrono::seconds(10);
  options.log = false;
  return options;
}

// Robot 0's software, reduced to its DDS behaviour: every clock it sees is
// answered with a TrackCommand at that stamp (forward at 0.2 m/s), until
// `answer_until` (simulated) is passed.
class FakeNode {
 public:
  explicit FakeNode(Time answer_until = Time::max()) : answer_until_(answer_until) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~FakeNode() { Stop(); }

  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  int scans = 0;     // Valid LaserScans of robot 0.
  int truths = 0;    // GroundTruthPose samples of robot 0.
  int answered = 0;  // TrackCommands written.
  int frames = 0;    // Valid RgbdImages of robot 0.
  Time last_answer = Time::min();

 private:
  using Endpoints =
      dds::Endpoints<dds::Reads<cartomatic_msgs_SimClock, cartomatic_msgs_LaserScan,
                                cartomatic_msgs_GroundTruthPose, cartomatic_msgs_RgbdImage>,
                     dds::Writes<cartomatic_msgs_TrackCommand>>;

  template <typename T, typename Fn>
  void Drain(Fn fn) {
    auto samples = peer_.endpoints->reader<T>().Take();
    if (!samples.ok()) return;
    for (size_t i = 0; i < samples->size(); ++i) {
      if (!samples->info(i).valid_data) continue;
      auto v = dds::FromMessage(samples->data(i), dds::MessageLimits{});
      if (v.ok()) fn(*v);
    }
  }

  void Loop() {
    while (!stop_) {
      Drain<cartomatic_msgs_LaserScan>([&](const dds::RobotSample<LaserScan>& s) {
        if (s.robot_id == 0) ++scans;
      });
      Drain<cartomatic_msgs_GroundTruthPose>([&](const dds::RobotSample<dds::StampedPose>& s) {
        if (s.robot_id == 0) ++truths;
      });
      Drain<cartomatic_msgs_RgbdImage>([&](const dds::RobotSample<RgbdFrame>& s) {
        if (s.robot_id == 0 && s.data.intrinsics.width == 80) ++frames;
      });
      Drain<cartomatic_msgs_SimClock>([&](const dds::SimClockState& c) {
        if (c.stamp > answer_until_ || c.stamp < last_answer) return;
        const auto command = dds::ToMessage(0, dds::TrackCommand{c.stamp, 0.2, 0.2});
        if (peer_.endpoints->writer<cartomatic_msgs_TrackCommand>().Write(command).ok()) {
          ++answered;
          last_answer = c.stamp;
        }
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  Time answer_until_;
  // Issue 17 §1: robot 0's sensor topics.
  dds::testing::TestPeer<Endpoints> peer_{dds::EndpointOptions{.robot = 0}};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(SimDdsRunner, RunsInLockstepWithANodeThatAnswersEveryClock) {
  process::ShutdownSignal shutdown;
  auto runner = SimDdsRunner::Create(OneRobotRoom(), Options(1.0), &shutdown);
  ASSERT_THAT(runner, IsOk());
  FakeNode node;
  ASSERT_THAT((*runner)->Run(), IsOk());
  node.Stop();

  const nlohmann::json stats = (*runner)->Stats();
  EXPECT_EQ(stats["mode"], "lockstep");
  EXPECT_EQ(stats["stop_reason"], "duration");
  EXPECT_NEAR(stats["simulated_s"].get<double>(), 1.0, 1e-9);
  const nlohmann::json& robot = stats["robots"][0];
  EXPECT_TRUE(robot["attached"].get<bool>());
  EXPECT_EQ(robot["lockstep_timeouts"], 0);
  // Every 50 ms period waited for its answer: 20 periods, plus the hold at t = 0.
  EXPECT_GE(robot["commands"].get<int>(), 20);
  // 0.2 m/s for a second, minus the acceleration.
  EXPECT_GT(robot["distance_m"].get<double>(), 0.05);
  EXPECT_LT(robot["distance_m"].get<double>(), 0.25);
  // Sensors of that second: the 40 Hz LIDAR and the 10 Hz ground truth.
  EXPECT_GE(node.scans, 30);
  EXPECT_GE(node.truths, 9);
  EXPECT_EQ(stats["dropped_total"], 0);
}

TEST(SimDdsRunner, PublishesKinectFramesWhenTheScenarioEnablesThem) {
  process::ShutdownSignal shutdown;
  LoadedScenario world = OneRobotRoom();
  world.scenario.rgbd.enabled = true;
  world.scenario.rgbd.rate_hz = 4.0;
  world.scenario.rgbd.width = 80;
  world.scenario.rgbd.height = 60;
  // Without a 3D world the runner refuses.
  EXPECT_FALSE(SimDdsRunner::Create(world, Options(1.0), &shutdown).ok());
  const sim::World plan(world.occupancy);
  auto world3d = sim::BuildWorld3D(plan, world.scenario.world3d, nullptr, 1);
  ASSERT_THAT(world3d.status(), IsOk());
  world.world3d = std::make_shared<const sim::World3D>(std::move(world3d).value());
  auto runner = SimDdsRunner::Create(world, Options(1.0), &shutdown);
  ASSERT_THAT(runner, IsOk());
  FakeNode node;
  ASSERT_THAT((*runner)->Run(), IsOk());
  node.Stop();
  const nlohmann::json stats = (*runner)->Stats();
  // 4 Hz for a simulated second, each written once; best effort, so at
  // least one arrives.
  EXPECT_EQ(stats["bytes_written"]["cartomatic/RgbdImage"]["samples"], 4);
  EXPECT_GE(node.frames, 1);
  EXPECT_EQ(stats["dropped_total"], 0);
}

TEST(SimDdsRunner, DetachesANodeThatStopsAnsweringAndRunsOn) {
  process::ShutdownSignal shutdown;
  auto runner =
      SimDdsRunner::Create(OneRobotRoom(), Options(1.0, std::chrono::seconds(1)), &shutdown);
  ASSERT_THAT(runner, IsOk());
  FakeNode node(/*answer_until=*/TimeFromSeconds(0.5));
  ASSERT_THAT((*runner)->Run(), IsOk());
  node.Stop();

  const nlohmann::json stats = (*runner)->Stats();
  EXPECT_EQ(stats["stop_reason"], "duration");
  EXPECT_NEAR(stats["simulated_s"].get<double>(), 1.0, 1e-9);
  const nlohmann::json& robot = stats["robots"][0];
  EXPECT_FALSE(robot["attached"].get<bool>());
  EXPECT_EQ(robot["lockstep_timeouts"], 1);
  EXPECT_EQ(node.last_answer, TimeFromSeconds(0.5));
}

TEST(SimDdsRunner, StopsOnAShutdownRequest) {
  process::ShutdownSignal shutdown;
  // Free run at real time, no robot to wait for: only the request ends it early.
  auto runner = SimDdsRunner::Create(OneRobotRoom(/*speed=*/1.0), Options(60.0), &shutdown);
  ASSERT_THAT(runner, IsOk());
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    shutdown.Request();
  });
  ASSERT_THAT((*runner)->Run(), IsOk());
  stopper.join();
  const nlohmann::json stats = (*runner)->Stats();
  EXPECT_EQ(stats["mode"], "free_run");
  EXPECT_EQ(stats["stop_reason"], "signal");
  EXPECT_GT(stats["simulated_s"].get<double>(), 0.1);
  EXPECT_LT(stats["simulated_s"].get<double>(), 5.0);
}

}  // namespace
}  // namespace cartomatic::sim_dds
