// The node's DDS adapter in-process against real Cyclone DDS: the test plays
// the simulator (SimClock, LaserScan) and the mission (MissionCommand), and
// reads what the node publishes (TrackCommand, RobotState).
#include "robot/node_dds/minirex_node.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "shared/dds/conversions.h"
#include "shared/dds/dds_test_util.h"
#include "shared/dds/endpoints.h"
#include "shared/io/file_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::node_dds {
namespace {

using ::cartomatic::testing::IsNearly;
using ::cartomatic::testing::IsOk;

const uint32_t kDomain = dds::testing::TestDomainId();

// The rest of the world, seen from the node.
class World {
 public:
  using Endpoints =
      dds::Endpoints<dds::Reads<cartomatic_msgs_TrackCommand, cartomatic_msgs_RobotState,
                                cartomatic_msgs_Keyframe>,
                     dds::Writes<cartomatic_msgs_SimClock, cartomatic_msgs_LaserScan,
                                 cartomatic_msgs_MissionCommand, cartomatic_msgs_RgbdImage>>;

  Endpoints& endpoints() { return *peer_.endpoints; }

  // Takes what the node published so far.
  void Collect() {
    auto commands = endpoints().reader<cartomatic_msgs_TrackCommand>().Take();
    ASSERT_THAT(commands, IsOk());
    for (size_t i = 0; i < commands->size(); ++i) {
      if (!commands->info(i).valid_data) continue;
      auto c = dds::FromMessage(commands->data(i), dds::MessageLimits{});
      ASSERT_THAT(c, IsOk());
      this->commands.push_back(*c);
    }
    auto states = endpoints().reader<cartomatic_msgs_RobotState>().Take();
    ASSERT_THAT(states, IsOk());
    for (size_t i = 0; i < states->size(); ++i) {
      // The end of an instance rides on its last sample, or comes key-only.
      if (states->info(i).instance_state == dds::InstanceState::kDisposed) disposed = true;
      if (!states->info(i).valid_data) continue;
      auto s = dds::FromMessage(states->data(i), dds::MessageLimits{});
      ASSERT_THAT(s, IsOk());
      this->states.push_back(*s);
    }
    auto keyframes = endpoints().reader<cartomatic_msgs_Keyframe>().Take();
    ASSERT_THAT(keyframes, IsOk());
    for (size_t i = 0; i < keyframes->size(); ++i) {
      if (keyframes->info(i).valid_data) ++this->keyframes;
    }
  }

  std::vector<dds::RobotSample<dds::TrackCommand>> commands;
  std::vector<RobotStatus> states;
  int keyframes = 0;
  bool disposed = false;

 private:
  // Issue 17 §1: robot 0's sensor topics, the node's.
  dds::testing::TestPeer<Endpoints> peer_{dds::EndpointOptions{.robot = 0}};
};

// Runs the node and collects until `done` holds (at most ~5 s of wall time).
template <typename Pred>
bool RunUntil(MinirexNode& node, World& world, Pred done) {
  for (int round = 0; round < 500; ++round) {
    if (!node.RunOnce(std::chrono::milliseconds(10)).ok()) return false;
    world.Collect();
    if (done()) return true;
  }
  return false;
}

MinirexNodeOptions Options(const std::string& out_dir = {}) {
  MinirexNodeOptions options;
  options.robot = 0;
  options.start = Pose2(1.0, 2.0, 0.5);
  options.domain = kDomain;
  options.max_robots = 4;
  options.out_dir = out_dir;
  return options;
}

// A 270° scan of a round room, 2 m all around.
LaserScan RoundRoomScan(Time stamp) {
  LaserScan scan;
  scan.stamp = stamp;
  scan.angle_min = -3.0 * M_PI / 4.0;
  scan.angle_increment = 1.5 * M_PI / 540.0;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  scan.ranges.assign(541, 2.0f);
  return scan;
}

bool HasCommandAt(const World& world, Time stamp) {
  for (const auto& c : world.commands) {
    if (c.robot_id == 0 && c.data.stamp == stamp) return true;
  }
  return false;
}

TEST(MinirexNode, AnswersEachClockWithATrackCommandAndReportsItselfIdle) {
  World world;
  auto node = MinirexNode::Create(Options());
  ASSERT_THAT(node, IsOk());
  auto& clock = world.endpoints().writer<cartomatic_msgs_SimClock>();
  ASSERT_TRUE(RunUntil(**node, world, [&] { return clock.MatchedReaders() == 1; }));

  const Time t1 = TimeFromSeconds(0.05);
  ASSERT_THAT(clock.Write(dds::ToMessage(dds::SimClockState{t1, 0.0, false})), IsOk());
  ASSERT_TRUE(
      RunUntil(**node, world, [&] { return HasCommandAt(world, t1) && !world.states.empty(); }));
  // Idle: tracks stopped, at its known start.
  EXPECT_EQ(world.commands.back().data.left_speed, 0.0);
  EXPECT_EQ(world.commands.back().data.right_speed, 0.0);
  EXPECT_EQ(world.states.back().robot, 0);
  EXPECT_EQ(world.states.back().mode, RobotMode::kIdle);
  EXPECT_THAT(world.states.back().pose, IsNearly(Pose2(1.0, 2.0, 0.5), 1e-6));

  const Time t2 = TimeFromSeconds(0.10);
  ASSERT_THAT(clock.Write(dds::ToMessage(dds::SimClockState{t2, 0.0, false})), IsOk());
  ASSERT_TRUE(RunUntil(**node, world, [&] { return HasCommandAt(world, t2); }));
}

TEST(MinirexNode, StartCommandTakesItFromIdleToExploring) {
  World world;
  auto node = MinirexNode::Create(Options());
  ASSERT_THAT(node, IsOk());
  auto& clock = world.endpoints().writer<cartomatic_msgs_SimClock>();
  auto& scans = world.endpoints().writer<cartomatic_msgs_LaserScan>();
  auto& mission = world.endpoints().writer<cartomatic_msgs_MissionCommand>();
  ASSERT_TRUE(RunUntil(**node, world, [&] {
    return clock.MatchedReaders() == 1 && scans.MatchedReaders() == 1 &&
           mission.MatchedReaders() == 1;
  }));

  MissionCommand start = MissionCommand::Of(MissionCommandKind::kStart);
  start.mission_id = 1;
  ASSERT_THAT(mission.Write(dds::ToMessage(start)), IsOk());
  // Clocks (with a scan each) until the node reports a mode other than idle.
  for (int k = 1; k <= 40; ++k) {
    const Time t = TimeFromSeconds(0.05 * k);
    ASSERT_THAT(scans.Write(dds::ToMessage(0, RoundRoomScan(t))), IsOk());
    ASSERT_THAT(clock.Write(dds::ToMessage(dds::SimClockState{t, 0.0, false})), IsOk());
    ASSERT_TRUE(RunUntil(**node, world, [&] { return HasCommandAt(world, t); })) << k;
    if (!world.states.empty() && world.states.back().mode != RobotMode::kIdle) break;
  }
  ASSERT_FALSE(world.states.empty());
  EXPECT_EQ(world.states.back().mode, RobotMode::kExploring) << world.states.back().detail;
}

// The end of a mission without a race (docs/node.md "Keeping the keyframes"):
// the abort comes after the last SimClock, with a keyframe scan just before
// it. Without another clock the node publishes its keyframes and a RobotState
// in its final mode whose count is final: the keyframes it published.
TEST(MinirexNode, AnnouncesItsFinalKeyframeCountWithoutAnotherClock) {
  World world;
  auto node = MinirexNode::Create(Options());
  ASSERT_THAT(node, IsOk());
  auto& clock = world.endpoints().writer<cartomatic_msgs_SimClock>();
  auto& scans = world.endpoints().writer<cartomatic_msgs_LaserScan>();
  auto& mission = world.endpoints().writer<cartomatic_msgs_MissionCommand>();
  ASSERT_TRUE(RunUntil(**node, world, [&] {
    return clock.MatchedReaders() == 1 && scans.MatchedReaders() == 1 &&
           mission.MatchedReaders() == 1 &&
           world.endpoints().reader<cartomatic_msgs_Keyframe>().MatchedWriters() == 1;
  }));
  MissionCommand start = MissionCommand::Of(MissionCommandKind::kStart);
  start.mission_id = 1;
  ASSERT_THAT(mission.Write(dds::ToMessage(start)), IsOk());
  ASSERT_TRUE(RunUntil(**node, world, [&] { return (*node)->node().mode() != RobotMode::kIdle; }));
  for (int k = 1; k <= 4; ++k) {
    const Time t = TimeFromSeconds(0.05 * k);
    ASSERT_THAT(scans.Write(dds::ToMessage(0, RoundRoomScan(t))), IsOk());
    ASSERT_THAT(clock.Write(dds::ToMessage(dds::SimClockState{t, 0.0, false})), IsOk());
    ASSERT_TRUE(RunUntil(**node, world, [&] { return HasCommandAt(world, t); })) << k;
  }
  // Past keyframe_interval (5 s) since the first keyframe: this scan is one.
  const int before = (*node)->node().slam().keyframes();
  ASSERT_THAT(scans.Write(dds::ToMessage(0, RoundRoomScan(TimeFromSeconds(6.0)))), IsOk());
  // Issue 17 §3: in lockstep a scan is applied at its clock.
  ASSERT_THAT(clock.Write(dds::ToMessage(dds::SimClockState{TimeFromSeconds(6.0), 0.0, false})),
              IsOk());
  ASSERT_TRUE(RunUntil(**node, world, [&] { return (*node)->node().slam().keyframes() > before; }));
  MissionCommand abort = MissionCommand::Of(MissionCommandKind::kAbort);
  abort.mission_id = 1;
  ASSERT_THAT(mission.Write(dds::ToMessage(abort)), IsOk());
  const int recorded = (*node)->node().slam().keyframes();
  ASSERT_TRUE(RunUntil(**node, world,
                       [&] {
                         return !world.states.empty() &&
                                world.states.back().mode == RobotMode::kAborted &&
                                world.keyframes == recorded;
                       }))
      << world.keyframes << " keyframes of " << recorded;
  EXPECT_EQ(world.states.back().keyframes_recorded, static_cast<uint32_t>(recorded));
  EXPECT_EQ(world.states.back().stamp, TimeFromSeconds(6.0));  // The last clock's.
  // Scans go on arriving (the LIDAR runs); in the final mode none is a keyframe.
  ASSERT_THAT(scans.Write(dds::ToMessage(0, RoundRoomScan(TimeFromSeconds(12.0)))), IsOk());
  ASSERT_THAT(clock.Write(dds::ToMessage(dds::SimClockState{TimeFromSeconds(12.0), 0.0, false})),
              IsOk());
  RunUntil(**node, world, [&] { return (*node)->node().slam().scans() >= 6; });
  EXPECT_EQ((*node)->node().slam().keyframes(), recorded);
}

TEST(MinirexNode, TakesOnlyItsOwnScansAndAtStopDisposesItsStateAndWritesItsFiles) {
  const std::string out = cartomatic::testing::TempDir();
  World world;
  auto node = MinirexNode::Create(Options(out));
  ASSERT_THAT(node, IsOk());
  auto& clock = world.endpoints().writer<cartomatic_msgs_SimClock>();
  auto& scans = world.endpoints().writer<cartomatic_msgs_LaserScan>();
  ASSERT_TRUE(RunUntil(**node, world,
                       [&] { return clock.MatchedReaders() == 1 && scans.MatchedReaders() == 1; }));

  const Time t = TimeFromSeconds(0.05);
  ASSERT_THAT(scans.Write(dds::ToMessage(1, RoundRoomScan(t))), IsOk());  // Another robot's.
  ASSERT_THAT(scans.Write(dds::ToMessage(0, RoundRoomScan(t))), IsOk());
  ASSERT_THAT(clock.Write(dds::ToMessage(dds::SimClockState{t, 0.0, false})), IsOk());
  ASSERT_TRUE(RunUntil(**node, world, [&] { return HasCommandAt(world, t); }));

  ASSERT_THAT((*node)->Stop(), IsOk());
  ASSERT_TRUE(RunUntil(**node, world, [&] { return world.disposed; }));
  for (const char* f : {"map.pgm", "map.yaml", "map.png", "trajectory.txt"}) {
    EXPECT_TRUE(io::ReadFileToString(out + "/robot_0/" + f).ok()) << f;
  }
  auto text = io::ReadFileToString(out + "/robot_0/stats.json");
  ASSERT_THAT(text, IsOk());
  const nlohmann::json stats = nlohmann::json::parse(*text);
  EXPECT_EQ(stats["robot"], 0);
  EXPECT_EQ(stats["scans"], 1);
  EXPECT_EQ(stats["state"], "idle");
  EXPECT_DOUBLE_EQ(stats["simulated_seconds"].get<double>(), 0.05);
  EXPECT_GE(stats["dds_bytes_written"]["cartomatic/TrackCommand"]["samples"].get<int>(), 1);
}

// A 160 x 120 Kinect frame: a wall 2 m away, depth rising by 1 mm per row.
RgbdFrame WallFrame(Time stamp, uint16_t wall_mm = 2000) {
  RgbdFrame f;
  f.stamp = stamp;
  f.intrinsics =
      CameraIntrinsics::FromFieldOfView(160, 120, 57.0 * M_PI / 180.0, 43.0 * M_PI / 180.0);
  f.depth_mm.resize(f.intrinsics.PixelCount());
  for (size_t i = 0; i < f.depth_mm.size(); ++i)
    f.depth_mm[i] = static_cast<uint16_t>(wall_mm + i / 160);
  f.rgb.assign(3 * f.intrinsics.PixelCount(), 128);
  return f;
}

TEST(MinirexNode, RgbdFramesReachTheNodeOverDds) {
  World world;
  auto node = MinirexNode::Create(Options());
  ASSERT_THAT(node, IsOk());
  auto& rgbd = world.endpoints().writer<cartomatic_msgs_RgbdImage>();
  ASSERT_TRUE(RunUntil(**node, world, [&] { return rgbd.MatchedReaders() == 1; }));
  // Best effort: write until one arrives (another robot's never counts).
  const node::RobotNode& n = (*node)->node();
  for (int k = 1; k <= 50 && n.rgbd_frames_received() == 0; ++k) {
    const Time t = TimeFromSeconds(0.5 * k);
    ASSERT_THAT(rgbd.Write(dds::ToMessage(1, WallFrame(t, 3000))), IsOk());
    ASSERT_THAT(rgbd.Write(dds::ToMessage(0, WallFrame(t))), IsOk());
    RunUntil(**node, world, [&] { return n.rgbd_frames_received() > 0; });
  }
  ASSERT_GT(n.rgbd_frames_received(), 0);
  ASSERT_TRUE(n.latest_rgbd_frame().has_value());
  const RgbdFrame& got = *n.latest_rgbd_frame();
  EXPECT_EQ(got.depth_mm, WallFrame(got.stamp).depth_mm);
  EXPECT_EQ(got.rgb.size(), 3u * 160u * 120u);
  EXPECT_NEAR(got.intrinsics.fx, 160 * 0.5 / std::tan(28.5 * M_PI / 180.0), 1e-9);
  // Own frames only: robot 1's wall is at 3 m.
  EXPECT_EQ(got.depth_mm.front(), 2000);
  EXPECT_EQ(n.rgbd_frames_dropped(), 0);
}

}  // namespace
}  // namespace cartomatic::node_dds
