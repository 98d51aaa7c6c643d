#include "robot/node/peer_table.h"

#include <gmock/gmock.h>

#include <chrono>

namespace cartomatic::node {
namespace {

using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::IsEmpty;

Time At(double seconds) { return TimeFromSeconds(seconds); }

PeerState State(int robot, double seconds, double x, RobotMode mode = RobotMode::kExploring) {
  return PeerState{robot, At(seconds), Pose2(x, 0.0, 0.0), mode};
}

TEST(PeerTableTest, ActivePeersAreTheRecentOnesByRobotId) {
  PeerTable table(1, PeerTableOptions{.timeout = 3.0});
  table.Update(State(2, 10.0, 2.0));
  table.Update(State(0, 8.0, 1.0));
  EXPECT_THAT(table.Active(At(10.5)),
              ElementsAre(Field(&PeerState::robot, 0), Field(&PeerState::robot, 2)));
  // Robot 0 is silent for more than the timeout at 11.5 s; robot 2 at 13.5 s.
  EXPECT_THAT(table.Active(At(11.5)), ElementsAre(Field(&PeerState::robot, 2)));
  EXPECT_THAT(table.Active(At(13.5)), IsEmpty());
}

TEST(PeerTableTest, IgnoresTheOwnStateAndOutOfOrderStates) {
  PeerTable table(1, {});
  table.Update(State(1, 10.0, 5.0));  // Our own state, delivered back by DDS.
  EXPECT_THAT(table.Active(At(10.0)), IsEmpty());
  table.Update(State(2, 10.0, 2.0));
  table.Update(State(2, 9.8, 1.9));  // Late: the stored state is newer.
  ASSERT_EQ(table.Active(At(10.0)).size(), 1u);
  EXPECT_DOUBLE_EQ(table.Active(At(10.0))[0].pose.x(), 2.0);
  // Far older: the peer's clock restarted, so it is its newest state.
  table.Update(State(2, 1.0, 0.5));
  ASSERT_EQ(table.Active(At(1.0)).size(), 1u);
  EXPECT_DOUBLE_EQ(table.Active(At(1.0))[0].pose.x(), 0.5);
}

TEST(PeerTableTest, ALostPeerLeavesTheRanksUntilItReportsAgain) {
  PeerTable table(0, {});
  table.Update(State(1, 10.0, 1.0));
  table.MarkLost(1);
  table.MarkLost(7);  // Never heard of: nothing to do.
  EXPECT_THAT(table.Active(At(10.0)), IsEmpty());
  table.Update(State(1, 10.2, 1.1));
  EXPECT_THAT(table.Active(At(10.2)), ElementsAre(Field(&PeerState::robot, 1)));
}

TEST(PeerTableTest, RebaseMovesTheStampsToTheNewClock) {
  PeerTable table(0, PeerTableOptions{.timeout = 3.0});
  table.Update(State(1, 100.0, 1.0));
  table.RebaseTime(-FromSeconds(99.0));  // The own clock restarted at 100 s -> 1 s.
  const std::vector<PeerState> active = table.Active(At(2.0));
  ASSERT_EQ(active.size(), 1u);
  EXPECT_EQ(active[0].stamp, At(1.0));
}

TEST(PeerTableTest, APeerStandsStillSinceItLastMovedMoreThanStillDistance) {
  PeerTable table(0, PeerTableOptions{.timeout = 3.0, .still_distance = 0.10});
  table.Update(State(1, 10.0, 1.0));
  table.Update(State(1, 11.0, 1.05));  // Jitter: still since 10 s.
  ASSERT_EQ(table.Active(At(11.0)).size(), 1u);
  EXPECT_EQ(table.Active(At(11.0))[0].still_since, At(10.0));
  table.Update(State(1, 12.0, 1.2));  // Moved 0.2 m from where it stood.
  EXPECT_EQ(table.Active(At(12.0))[0].still_since, At(12.0));
  table.Update(State(1, 13.0, 1.25));
  EXPECT_EQ(table.Active(At(13.0))[0].still_since, At(12.0));
  table.RebaseTime(-FromSeconds(12.0));
  EXPECT_EQ(table.Active(At(1.0))[0].still_since, At(0.0));
}

}  // namespace
}  // namespace cartomatic::node
