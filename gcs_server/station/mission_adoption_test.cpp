#include "gcs_server/station/mission_adoption.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace cartomatic::gcs {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;

Time At(double s) { return Time(FromSeconds(s)); }

MissionCommand Start(uint32_t mission, int robot = kAllRobots, double stamp_s = 0.0) {
  MissionCommand c = MissionCommand::Of(MissionCommandKind::kStart, robot);
  c.mission_id = mission;
  c.time_limit = std::chrono::seconds(900);
  c.strategy = "minpos";
  c.stamp = At(stamp_s);
  return c;
}

MissionCommand Abort(uint32_t mission) {
  MissionCommand c = MissionCommand::Of(MissionCommandKind::kAbort);
  c.mission_id = mission;
  return c;
}

TEST(MissionAdoptionTest, HandsOutTheStartOnceItHasSettled) {
  MissionAdoptionOptions options;
  options.settle = std::chrono::seconds(1);
  MissionAdoption adoption(options);
  adoption.OnCommand(Start(3, kAllRobots, 12.5), /*known=*/false, At(100));
  EXPECT_TRUE(adoption.pending());
  EXPECT_FALSE(adoption.Due(At(100.5)));  // The other commands may still come.
  std::optional<AdoptableMission> due = adoption.Due(At(101));
  ASSERT_TRUE(due);
  EXPECT_EQ(due->id, 3u);
  EXPECT_THAT(due->robots, IsEmpty());  // Every robot.
  EXPECT_EQ(due->time_limit, std::chrono::seconds(900));
  EXPECT_EQ(due->strategy, "minpos");
  EXPECT_EQ(due->started, At(12.5));
  EXPECT_FALSE(due->aborted);
  // Once: the history delivered again (a reconnection) adopts nothing more.
  EXPECT_FALSE(adoption.Due(At(200)));
  adoption.OnCommand(Start(3), false, At(201));
  EXPECT_FALSE(adoption.pending());
}

TEST(MissionAdoptionTest, AddressedStartsAreCollectedAndTheNewestMissionWins) {
  MissionAdoption adoption;
  // The history of two missions: an old one (ended, its abort kept) and the
  // running one, started one robot at a time.
  adoption.OnCommand(Start(1), false, At(10));
  adoption.OnCommand(Abort(1), false, At(10));
  adoption.OnCommand(Start(2, 2), false, At(10));
  adoption.OnCommand(Start(2, 0), false, At(10));
  adoption.OnCommand(Start(2, 0), false, At(10));  // Twice: once in the list.
  adoption.OnCommand(Start(1), false, At(10.2));   // An older mission after it: ignored.
  std::optional<AdoptableMission> due = adoption.Due(At(12));
  ASSERT_TRUE(due);
  EXPECT_EQ(due->id, 2u);
  EXPECT_THAT(due->robots, ElementsAre(0, 2));
  EXPECT_FALSE(due->started);  // Unstamped: the station uses its mission clock.
  EXPECT_FALSE(due->aborted);
}

TEST(MissionAdoptionTest, AnAbortInTheHistoryMarksTheMissionEnded) {
  MissionAdoption adoption;
  adoption.OnCommand(Start(4), false, At(0));
  adoption.OnCommand(Abort(4), false, At(0));
  std::optional<AdoptableMission> due = adoption.Due(At(5));
  ASSERT_TRUE(due);  // Still adopted: its keyframes are to be collected.
  EXPECT_TRUE(due->aborted);
}

TEST(MissionAdoptionTest, KnownMissionsAndOtherCommandsAreNotAdopted) {
  MissionAdoption adoption;
  adoption.OnCommand(Start(0), false, At(0));  // No mission id.
  MissionCommand stop = MissionCommand::Of(MissionCommandKind::kStopRobot, 1);
  stop.mission_id = 5;
  adoption.OnCommand(stop, false, At(0));
  EXPECT_FALSE(adoption.pending());
  adoption.OnCommand(Start(6), /*known=*/true, At(0));  // The station runs it already.
  adoption.OnCommand(Start(6), false, At(1));
  EXPECT_FALSE(adoption.pending());
  adoption.Ignore(7);  // Started by this station.
  adoption.OnCommand(Start(7), false, At(0));
  EXPECT_FALSE(adoption.Due(At(10)));
  // A pending start the station turns out to know (it resumed it) is dropped.
  adoption.OnCommand(Start(8), false, At(0));
  adoption.OnCommand(Start(8), true, At(0.5));
  EXPECT_FALSE(adoption.Due(At(10)));
}

}  // namespace
}  // namespace cartomatic::gcs
