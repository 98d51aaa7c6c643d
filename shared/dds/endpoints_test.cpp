// Endpoints against real Cyclone DDS: two "processes" (participants) declare
// their sets, and samples flow between them through the typed readers and writers.
#include "shared/dds/endpoints.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <optional>

#include "shared/dds/conversions.h"
#include "shared/dds/dds_test_util.h"
#include "shared/testing/matchers.h"

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsOk;
using testing::TestDomainId;
using testing::WaitUntil;

// A node-like set: reads the clock and the fleet's states, writes its own
// state (RobotState both ways: one topic) and track commands.
using NodeSide = Endpoints<Reads<cartomatic_msgs_SimClock, cartomatic_msgs_RobotState>,
                           Writes<cartomatic_msgs_RobotState, cartomatic_msgs_TrackCommand>>;
// The simulator-like peer: the other direction.
using SimSide = Endpoints<Reads<cartomatic_msgs_TrackCommand, cartomatic_msgs_RobotState>,
                          Writes<cartomatic_msgs_SimClock>>;

// Takes from `reader` until a valid sample arrives (or 5 s pass), converted.
template <typename T>
auto TakeOne(Reader<T>& reader) -> std::optional<decltype(FromMessage(T{}, MessageLimits{}))> {
  std::optional<decltype(FromMessage(T{}, MessageLimits{}))> out;
  WaitUntil([&] {
    auto samples = reader.Take();
    if (!samples.ok()) return false;
    for (size_t i = 0; i < samples->size() && !out; ++i) {
      if (samples->info(i).valid_data) out = FromMessage(samples->data(i), MessageLimits{});
    }
    return out.has_value();
  });
  return out;
}

TEST(Endpoints, CreatesOneTopicPerTypeSharedByItsReaderAndWriter) {
  auto participant = Participant::Create(TestDomainId());
  ASSERT_THAT(participant, IsOk());
  auto node = NodeSide::Create(*participant);
  ASSERT_THAT(node, IsOk());
  using State = cartomatic_msgs_RobotState;
  const dds_entity_t topic = (*node)->topic<State>().handle();
  EXPECT_GT(topic, 0);
  EXPECT_EQ(dds_get_topic((*node)->reader<State>().handle()), topic);
  EXPECT_EQ(dds_get_topic((*node)->writer<State>().handle()), topic);
  EXPECT_EQ(dds_get_topic((*node)->writer<cartomatic_msgs_TrackCommand>().handle()),
            (*node)->topic<cartomatic_msgs_TrackCommand>().handle());
}

TEST(Endpoints, SamplesFlowBetweenTwoSetsAndWritesAreCounted) {
  auto node_participant = Participant::Create(TestDomainId());
  auto sim_participant = Participant::Create(TestDomainId());
  ASSERT_THAT(node_participant, IsOk());
  ASSERT_THAT(sim_participant, IsOk());
  BytesCounter node_bytes;
  auto node = NodeSide::Create(*node_participant, {.bytes = &node_bytes});
  auto sim = SimSide::Create(*sim_participant);
  ASSERT_THAT(node, IsOk());
  ASSERT_THAT(sim, IsOk());

  auto& command_writer = (*node)->writer<cartomatic_msgs_TrackCommand>();
  auto& clock_writer = (*sim)->writer<cartomatic_msgs_SimClock>();
  ASSERT_TRUE(WaitUntil([&] { return command_writer.MatchedReaders() == 1; }));
  ASSERT_TRUE(WaitUntil([&] { return clock_writer.MatchedReaders() == 1; }));
  // The node's own RobotState reader matches its writer too (one topic, two endpoints).
  auto& state_writer = (*node)->writer<cartomatic_msgs_RobotState>();
  ASSERT_TRUE(WaitUntil([&] { return state_writer.MatchedReaders() == 2; }));

  const Time t = TimeFromSeconds(1.5);
  ASSERT_THAT(command_writer.Write(ToMessage(2, TrackCommand{t, 0.25, -0.25})), IsOk());
  auto command = TakeOne((*sim)->reader<cartomatic_msgs_TrackCommand>());
  ASSERT_TRUE(command.has_value());
  ASSERT_THAT(*command, IsOk());
  EXPECT_EQ((*command)->robot_id, 2);
  EXPECT_EQ((*command)->data.stamp, t);
  EXPECT_DOUBLE_EQ((*command)->data.left_speed, 0.25);

  RobotStatus status;
  status.robot = 2;
  status.stamp = t;
  status.mode = RobotMode::kExploring;
  ASSERT_THAT(state_writer.Write(ToMessage(status)), IsOk());
  for (Reader<cartomatic_msgs_RobotState>* reader :
       {&(*sim)->reader<cartomatic_msgs_RobotState>(),
        &(*node)->reader<cartomatic_msgs_RobotState>()}) {
    auto state = TakeOne(*reader);
    ASSERT_TRUE(state.has_value());
    ASSERT_THAT(*state, IsOk());
    EXPECT_EQ((*state)->mode, RobotMode::kExploring);
  }

  ASSERT_THAT(clock_writer.Write(ToMessage(SimClockState{t, 0.0, false})), IsOk());
  auto clock = TakeOne((*node)->reader<cartomatic_msgs_SimClock>());
  ASSERT_TRUE(clock.has_value());
  ASSERT_THAT(*clock, IsOk());
  EXPECT_EQ((*clock)->stamp, t);

  // The node's writers share its counter; the simulator's were given none.
  EXPECT_EQ(node_bytes.Snapshot().at("cartomatic/TrackCommand").samples, 1u);
  EXPECT_EQ(node_bytes.Snapshot().at("cartomatic/RobotState").samples, 1u);
}

TEST(Endpoints, FailsWithTheCycloneErrorOfTheFirstTopic) {
  auto participant = Participant::Create(TestDomainId());
  ASSERT_THAT(participant, IsOk());
  Participant keep = std::move(participant).value();
  Participant& gone = *participant;  // Moved from: no entity any more.
  auto node = NodeSide::Create(gone);
  ASSERT_FALSE(node.ok());
  EXPECT_THAT(node.status().message(),
              ::testing::HasSubstr("dds_create_topic(cartomatic/SimClock)"));
}

}  // namespace
}  // namespace cartomatic::dds
