#include "shared/core/fleet.h"

#include <gtest/gtest.h>

namespace cartomatic {
namespace {

TEST(RobotModeTest, NamesRoundTripAndWireValuesAreTheProtocols) {
  for (uint8_t v = 0; v < kRobotModeCount; ++v) {
    const std::optional<RobotMode> mode = RobotModeFromWire(v);
    ASSERT_TRUE(mode.has_value()) << int{v};
    EXPECT_EQ(static_cast<uint8_t>(*mode), v);
    EXPECT_EQ(RobotModeFromName(RobotModeName(*mode)), mode);
  }
  EXPECT_EQ(RobotModeName(RobotMode::kReturning), "returning");
  EXPECT_EQ(static_cast<uint8_t>(RobotMode::kFailed), 6);
  EXPECT_FALSE(RobotModeFromWire(kRobotModeCount).has_value());
  EXPECT_FALSE(RobotModeFromName("Exploring").has_value());
  EXPECT_EQ(RobotModeName(static_cast<RobotMode>(200)), "invalid");
}

TEST(LocalisationStateTest, NamesRoundTripAndWireValuesAreTheProtocols) {
  for (uint8_t v = 0; v < kLocalisationStateCount; ++v) {
    const std::optional<LocalisationState> state = LocalisationStateFromWire(v);
    ASSERT_TRUE(state.has_value());
    EXPECT_EQ(LocalisationStateFromName(LocalisationStateName(*state)), state);
  }
  EXPECT_EQ(LocalisationStateName(LocalisationState::kLost), "lost");
  EXPECT_FALSE(LocalisationStateFromWire(kLocalisationStateCount).has_value());
  EXPECT_FALSE(LocalisationStateFromName("LOST").has_value());
}

TEST(RobotModeTest, FinalModesAreTheOnesInWhichARobotNoLongerMoves) {
  EXPECT_FALSE(IsFinal(RobotMode::kIdle));
  EXPECT_FALSE(IsFinal(RobotMode::kExploring));
  EXPECT_FALSE(IsFinal(RobotMode::kReturning));
  EXPECT_TRUE(IsFinal(RobotMode::kDone));
  EXPECT_TRUE(IsFinal(RobotMode::kAborted));
  EXPECT_TRUE(IsFinal(RobotMode::kStuck));
  EXPECT_TRUE(IsFinal(RobotMode::kFailed));
}

TEST(MissionCommandTest, AddressesOneRobotOrAll) {
  const MissionCommand all = MissionCommand::Of(MissionCommandKind::kAbort);
  EXPECT_TRUE(all.Addresses(0));
  EXPECT_TRUE(all.Addresses(7));
  const MissionCommand one = MissionCommand::Of(MissionCommandKind::kStopRobot, 3);
  EXPECT_TRUE(one.Addresses(3));
  EXPECT_FALSE(one.Addresses(2));
  EXPECT_EQ(MissionCommandKindName(MissionCommandKind::kReturnHome), "return_home");
  EXPECT_FALSE(MissionCommandKindFromWire(kMissionCommandKindCount).has_value());
}

TEST(MissionEndTest, NamesRoundTrip) {
  for (MissionEnd e : {MissionEnd::kAllFinished, MissionEnd::kTimeLimit, MissionEnd::kAborted,
                       MissionEnd::kInterrupted, MissionEnd::kServerRestart}) {
    EXPECT_EQ(MissionEndFromName(MissionEndName(e)), e);
  }
  EXPECT_EQ(MissionEndName(MissionEnd::kAllFinished), "all_finished");
  EXPECT_FALSE(MissionEndFromName("finished").has_value());
}

}  // namespace
}  // namespace cartomatic
