// The mission's DDS side in-process against real Cyclone DDS: the test plays
// the fleet (SimClock, RobotState, MapTile) and reads the MissionCommands the
// supervisor publishes through the bus.
#include "robot/mission_run/mission_bus.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shared/dds/conversions.h"
#include "shared/dds/dds_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::mission_run {
namespace {

using ::cartomatic::testing::IsOk;

// The supervisor's world: its commands go out on the bus.
class BusActions : public mission::SupervisorActions {
 public:
  Status Publish(const MissionCommand& command) override { return bus->Publish(command); }
  Status RequestStart(const MissionCommand&, int) override { return Status::Ok(); }
  Status RequestAbort(uint32_t) override { return Status::Ok(); }
  void PromptOperator() override {}
  void KillRobot(int) override {}
  void Note(const std::string&) override {}
  MissionBus* bus = nullptr;
};

using Fleet = dds::Endpoints<
    dds::Reads<cartomatic_msgs_MissionCommand>,
    dds::Writes<cartomatic_msgs_SimClock, cartomatic_msgs_RobotState, cartomatic_msgs_MapTile>>;

RobotStatus State(int robot, double t, RobotMode mode) {
  RobotStatus s;
  s.robot = robot;
  s.stamp = TimeFromSeconds(t);
  s.mode = mode;
  return s;
}

TEST(MissionBus, FeedsTheSupervisorCountsEachRobotAndPublishesItsStart) {
  dds::testing::TestPeer<Fleet> fleet;
  BusActions actions;
  ManualClock wall;
  mission::MissionSupervisorOptions options;
  options.monitor.robots = 2;
  mission::MissionSupervisor supervisor(
      Grid2D<uint8_t>(MapLimits(0.1, Eigen::Vector2d::Zero(), 10, 10), 1), options, &actions,
      &wall);
  auto bus = MissionBus::Create(dds::testing::TestDomainId(), 2, &supervisor);
  ASSERT_THAT(bus, IsOk());
  actions.bus = bus->get();
  Fleet& f = *fleet.endpoints;
  auto run = [&](auto done) {
    return dds::testing::WaitUntil([&] {
      (void)(*bus)->RunOnce(std::chrono::milliseconds(5));
      supervisor.Step();
      return done();
    });
  };
  ASSERT_TRUE(run([&] {
    return f.writer<cartomatic_msgs_RobotState>().MatchedReaders() == 1 &&
           f.writer<cartomatic_msgs_SimClock>().MatchedReaders() == 1 &&
           f.reader<cartomatic_msgs_MissionCommand>().MatchedWriters() == 1;
  }));

  ASSERT_THAT(f.writer<cartomatic_msgs_SimClock>().Write(
                  dds::ToMessage(dds::SimClockState{TimeFromSeconds(1.0), 0.0, false})),
              IsOk());
  ASSERT_THAT(
      f.writer<cartomatic_msgs_RobotState>().Write(dds::ToMessage(State(0, 1.0, RobotMode::kIdle))),
      IsOk());
  ASSERT_THAT(
      f.writer<cartomatic_msgs_RobotState>().Write(dds::ToMessage(State(1, 1.0, RobotMode::kIdle))),
      IsOk());
  ASSERT_THAT(f.writer<cartomatic_msgs_RobotState>().Write(
                  dds::ToMessage(State(7, 1.0, RobotMode::kIdle))),  // Not in this mission.
              IsOk());
  // Every robot idle and a clock: the supervisor starts, on the bus.
  ASSERT_TRUE(run([&] { return supervisor.monitor().started(); }));
  EXPECT_EQ(supervisor.clock(), TimeFromSeconds(1.0));
  std::optional<MissionCommand> start;
  ASSERT_TRUE(dds::testing::WaitUntil([&] {
    auto samples = f.reader<cartomatic_msgs_MissionCommand>().Take();
    for (size_t i = 0; samples.ok() && i < samples->size(); ++i) {
      if (!samples->info(i).valid_data) continue;
      auto c = dds::FromMessage(samples->data(i), dds::MessageLimits{});
      if (c.ok()) start = *c;
    }
    return start.has_value();
  }));
  EXPECT_EQ(start->kind, MissionCommandKind::kStart);
  EXPECT_EQ(start->mission_id, 1u);

  MapTile tile;
  tile.level = 1;
  tile.version = 1;
  tile.resolution = 0.1;
  tile.cells.fill(0);
  ASSERT_THAT(f.writer<cartomatic_msgs_MapTile>().Write(dds::ToMessage(1, tile)), IsOk());
  ASSERT_TRUE(run([&] { return (*bus)->received()[1].topics.contains("cartomatic/MapTile"); }));
  EXPECT_EQ((*bus)->received()[0].topics.at("cartomatic/RobotState").samples, 1u);
  EXPECT_EQ((*bus)->drops().count("cartomatic/RobotState"), 1u);  // Robot 7.

  // Robot 1's node stops: its state is disposed, and it is lost to the mission.
  cartomatic_msgs_RobotState key{};
  key.robot_id = 1;
  ASSERT_THAT(f.writer<cartomatic_msgs_RobotState>().Dispose(key), IsOk());
  ASSERT_TRUE(run([&] { return supervisor.monitor().robot(1).lost; }));
  EXPECT_EQ(supervisor.monitor().robot(1).lost_reason, "RobotState disposed (node stopped)");
  EXPECT_FALSE(supervisor.monitor().robot(0).lost);
}

}  // namespace
}  // namespace cartomatic::mission_run
