#include "robot/mission/mission_monitor.h"

#include <gmock/gmock.h>

#include "shared/testing/matchers.h"

namespace cartomatic::mission {
namespace {

using ::testing::DoubleNear;
using testing::IsOk;
using ::testing::Not;
using ::testing::Optional;

constexpr double kTileResolution = 0.1;

// A reachable mask of 12.8 x 6.4 m (two level-1 tiles side by side at 0.1 m),
// at 0.05 m like a floor plan.
Grid2D<uint8_t> Reachable() {
  return Grid2D<uint8_t>(MapLimits(0.05, Eigen::Vector2d(0.0, 0.0), 256, 128), 1);
}

MapTile Tile(int tx, uint64_t version, uint8_t fill, int level = 1) {
  MapTile t;
  t.key = TileKey{tx, 0};
  t.level = level;
  t.version = version;
  t.resolution = kTileResolution;
  t.cells.fill(fill);
  return t;
}

RobotReport Report(int robot, double t, RobotMode mode, double x = 0.0, double distance = 0.0) {
  RobotReport r;
  r.robot = robot;
  r.stamp = TimeFromSeconds(t);
  r.pose = Pose2(x, 0.0, 0.0);
  r.mode = mode;
  r.distance = distance;
  return r;
}

MissionMonitorOptions Options(int robots) {
  MissionMonitorOptions o;
  o.robots = robots;
  o.coverage_period = std::chrono::seconds(1);
  return o;
}

TEST(MissionMonitorTest, CoverageGrowsWithTilesOfAnyRobotAndTimesAreFromTheStart) {
  MissionMonitor m(Reachable(), Options(2));
  m.Start(TimeFromSeconds(10.0));
  ASSERT_EQ(m.coverage().size(), 1u);
  EXPECT_EQ(m.coverage()[0].fraction, 0.0);

  ASSERT_THAT(m.OnMapTile(0, Tile(0, 1, 0)), IsOk());  // Left half known.
  m.OnClock(TimeFromSeconds(11.0));
  ASSERT_EQ(m.coverage().size(), 2u);
  EXPECT_NEAR(m.coverage()[1].time_s, 1.0, 1e-9);
  EXPECT_NEAR(m.coverage()[1].fraction, 0.5, 1e-9);
  EXPECT_EQ(m.TimeToCoverage(0.9), std::nullopt);

  ASSERT_THAT(m.OnMapTile(1, Tile(1, 1, 100)), IsOk());  // The other robot, right half.
  m.OnClock(TimeFromSeconds(11.5));                      // Not due yet.
  EXPECT_EQ(m.coverage().size(), 2u);
  m.OnClock(TimeFromSeconds(12.0));
  EXPECT_NEAR(m.last_coverage(), 1.0, 1e-9);
  EXPECT_THAT(m.TimeToCoverage(0.9), Optional(DoubleNear(2.0, 1e-9)));
  EXPECT_THAT(m.TimeToCoverage(0.99), Optional(DoubleNear(2.0, 1e-9)));

  const Grid2D<uint8_t> merged = m.MergedMap();
  EXPECT_EQ(merged.width(), 2 * kTileSize);
  EXPECT_NEAR(merged.limits().resolution(), kTileResolution, 1e-12);
}

TEST(MissionMonitorTest, TilesOfOtherLevelsAreIgnored) {
  MissionMonitor m(Reachable(), Options(1));
  m.Start(Time());
  ASSERT_THAT(m.OnMapTile(0, Tile(0, 1, 0, /*level=*/0)), IsOk());
  EXPECT_EQ(m.MergedMap().limits().num_cells(), 0);
  m.OnClock(TimeFromSeconds(1.0));
  EXPECT_EQ(m.last_coverage(), 0.0);
}

TEST(MissionMonitorTest, UnknownRobotsAreRefused) {
  MissionMonitor m(Reachable(), Options(2));
  EXPECT_THAT(m.OnRobotReport(Report(2, 0.0, RobotMode::kIdle)), Not(IsOk()));
  EXPECT_THAT(m.OnMapTile(-1, Tile(0, 1, 0)), Not(IsOk()));
  EXPECT_THAT(m.OnGroundTruth(5, {}), Not(IsOk()));
}

TEST(MissionMonitorTest, DoneWhenEveryRobotIsFinalOrLost) {
  MissionMonitor m(Reachable(), Options(3));
  for (int r = 0; r < 3; ++r)
    ASSERT_THAT(m.OnRobotReport(Report(r, 0.0, RobotMode::kIdle)), IsOk());
  EXPECT_TRUE(m.AllIn(RobotMode::kIdle));
  EXPECT_EQ(m.Done(), std::nullopt);  // Not started.
  m.Start(TimeFromSeconds(0.2));
  ASSERT_THAT(m.OnRobotReport(Report(0, 5.0, RobotMode::kDone)), IsOk());
  ASSERT_THAT(m.OnRobotReport(Report(1, 5.0, RobotMode::kStuck)), IsOk());
  ASSERT_THAT(m.OnRobotReport(Report(2, 5.0, RobotMode::kExploring)), IsOk());
  EXPECT_EQ(m.Done(), std::nullopt);
  m.OnRobotLost(2, "robot_2 (pid 1) killed by SIGKILL");
  EXPECT_EQ(m.Done(), MissionEnd::kAllFinished);
  EXPECT_TRUE(m.robot(2).lost);
  EXPECT_EQ(m.robot(2).mode, RobotMode::kExploring);
  EXPECT_THAT(m.robot(0).final_at, Optional(TimeFromSeconds(5.0)));
}

// A lapsed liveliness lease is a wall-clock event: the whole fleet's writers
// lapse at once when the machine stalls the runner. Silent robots keep the
// mission going; one that writes again is back; only a silence that lasts
// silent_grace in simulated time makes a robot lost.
TEST(MissionMonitorTest, SilentRobotsAreLostOnlyAfterTheGraceInSimulatedTime) {
  MissionMonitorOptions o = Options(3);
  o.silent_grace = std::chrono::seconds(10);
  MissionMonitor m(Reachable(), o);
  for (int r = 0; r < 3; ++r)
    ASSERT_THAT(m.OnRobotReport(Report(r, 0.0, RobotMode::kIdle)), IsOk());
  m.Start(TimeFromSeconds(0.0));
  ASSERT_THAT(m.OnRobotReport(Report(0, 5.0, RobotMode::kDone)), IsOk());
  m.OnClock(TimeFromSeconds(5.0));
  m.OnRobotSilent(1, "no writer");
  m.OnRobotSilent(2, "no writer");
  m.OnRobotSilent(2, "no writer");  // The same episode.
  EXPECT_EQ(m.Done(), std::nullopt);
  EXPECT_FALSE(m.robot(1).lost);

  // Robot 1 writes again within the grace: back, one silence on record.
  m.OnClock(TimeFromSeconds(9.0));
  ASSERT_THAT(m.OnRobotReport(Report(1, 9.0, RobotMode::kExploring)), IsOk());
  EXPECT_EQ(m.robot(1).silent_since, std::nullopt);
  EXPECT_EQ(m.robot(1).silences, 1);
  EXPECT_EQ(m.robot(2).silences, 1);

  // Robot 2 stays silent: lost at 15 s, not before.
  m.OnClock(TimeFromSeconds(14.9));
  EXPECT_FALSE(m.robot(2).lost);
  m.OnClock(TimeFromSeconds(15.0));
  EXPECT_TRUE(m.robot(2).lost);
  EXPECT_THAT(m.robot(2).lost_reason, ::testing::HasSubstr("no writer for 10.0 s"));
  EXPECT_FALSE(m.robot(1).lost);
  EXPECT_EQ(m.Done(), std::nullopt);  // Robot 1 still explores.
  ASSERT_THAT(m.OnRobotReport(Report(1, 16.0, RobotMode::kDone)), IsOk());
  EXPECT_EQ(m.Done(), MissionEnd::kAllFinished);
}

// A robot lost for a long silence was alive (scale: a starved machine let the
// 10 s lease lapse for nodes that answered every clock): its next report takes
// it back, so the mission neither ends early nor writes off its map. A robot
// whose process exited stays lost whatever arrives after.
TEST(MissionMonitorTest, ARobotLostForItsSilenceIsTakenBackByItsNextReport) {
  MissionMonitorOptions o = Options(3);
  o.silent_grace = std::chrono::seconds(10);
  MissionMonitor m(Reachable(), o);
  for (int r = 0; r < 3; ++r)
    ASSERT_THAT(m.OnRobotReport(Report(r, 0.0, RobotMode::kIdle)), IsOk());
  m.Start(TimeFromSeconds(0.0));
  ASSERT_THAT(m.OnRobotReport(Report(0, 1.0, RobotMode::kDone)), IsOk());
  m.OnClock(TimeFromSeconds(2.0));
  m.OnRobotSilent(1, "no writer");
  m.OnClock(TimeFromSeconds(12.0));
  ASSERT_TRUE(m.robot(1).lost);
  EXPECT_EQ(m.LostRobots(), std::vector<int>{});  // Its own reports never said lost.
  m.OnRobotLost(2, "robot_2 (pid 7) killed by SIGKILL");
  EXPECT_EQ(m.Done(), MissionEnd::kAllFinished);  // 0 done, 1 and 2 lost.

  // Robot 1 writes again: taken back, the mission goes on until it finishes.
  ASSERT_THAT(m.OnRobotReport(Report(1, 12.5, RobotMode::kExploring)), IsOk());
  EXPECT_FALSE(m.robot(1).lost);
  EXPECT_EQ(m.robot(1).returns, 1);
  EXPECT_EQ(m.robot(1).silences, 1);
  EXPECT_THAT(m.robot(1).lost_reason, ::testing::HasSubstr("taken back after: no writer"));
  EXPECT_EQ(m.Done(), std::nullopt);
  ASSERT_THAT(m.OnRobotReport(Report(1, 20.0, RobotMode::kDone)), IsOk());
  EXPECT_EQ(m.Done(), MissionEnd::kAllFinished);

  // A report after the process exit (one queued in DDS) does not revive robot 2.
  ASSERT_THAT(m.OnRobotReport(Report(2, 13.0, RobotMode::kExploring)), IsOk());
  EXPECT_TRUE(m.robot(2).lost);
  EXPECT_EQ(m.robot(2).returns, 0);

  // Silent, lost, then its process exits: lost for good.
  m.OnClock(TimeFromSeconds(21.0));
  m.OnRobotSilent(1, "no writer");
  m.OnClock(TimeFromSeconds(31.0));
  ASSERT_TRUE(m.robot(1).lost);
  m.OnRobotLost(1, "robot_1 (pid 8) exited with 1");
  ASSERT_THAT(m.OnRobotReport(Report(1, 31.5, RobotMode::kExploring)), IsOk());
  EXPECT_TRUE(m.robot(1).lost);
  EXPECT_THAT(m.robot(1).lost_reason, ::testing::HasSubstr("exited with 1"));
}

TEST(MissionMonitorTest, CountsLossesAndTheTimeSpentLost) {
  MissionMonitor m(Reachable(), Options(2));
  m.Start(TimeFromSeconds(0.0));
  auto report = [&](int robot, double t, LocalisationState state) {
    RobotReport r = Report(robot, t, RobotMode::kExploring);
    r.localisation = state;
    ASSERT_THAT(m.OnRobotReport(r), IsOk());
  };
  for (int k = 0; k <= 50; ++k) {
    const double t = 0.2 * k;
    // Robot 0: lost from 2 s to 4 s and from 6 s to the end; robot 1 never.
    const bool lost = (t >= 2.0 && t < 4.0) || t >= 6.0;
    report(0, t, lost ? LocalisationState::kLost : LocalisationState::kOk);
    report(1, t, k % 7 == 0 ? LocalisationState::kDegraded : LocalisationState::kOk);
  }
  EXPECT_EQ(m.robot(0).losses, 2);
  EXPECT_NEAR(m.robot(0).time_lost_s, 2.0 + 4.0, 1e-9);
  EXPECT_EQ(m.robot(0).localisation, LocalisationState::kLost);
  EXPECT_EQ(m.robot(1).losses, 0);
  EXPECT_EQ(m.robot(1).time_lost_s, 0.0);
}

TEST(MissionMonitorTest, TrustedCoverageLeavesOutTheTilesOfLostRobots) {
  MissionMonitor m(Reachable(), Options(2));
  m.Start(TimeFromSeconds(0.0));
  ASSERT_THAT(m.OnMapTile(0, Tile(0, 1, 0)), IsOk());  // Robot 0: left half.
  ASSERT_THAT(m.OnMapTile(1, Tile(1, 1, 0)), IsOk());  // Robot 1: right half.
  RobotReport ok = Report(0, 1.0, RobotMode::kExploring);
  ok.localisation_quality = 0.9;
  ASSERT_THAT(m.OnRobotReport(ok), IsOk());
  for (double t : {1.0, 2.0, 3.0, 4.0}) {
    RobotReport r = Report(1, t, RobotMode::kExploring);
    r.localisation = t < 3.0 ? LocalisationState::kDegraded : LocalisationState::kLost;
    r.localisation_quality = 0.5 - 0.1 * t;
    ASSERT_THAT(m.OnRobotReport(r), IsOk());
  }
  m.Finish();
  EXPECT_NEAR(m.last_coverage(), 1.0, 1e-9);
  EXPECT_EQ(m.LostRobots(), std::vector<int>{1});
  EXPECT_NEAR(m.TrustedCoverage(), 0.5, 1e-9);  // Only robot 0's half.
  EXPECT_NEAR(m.CoverageWithout({}), 1.0, 1e-9);
  EXPECT_NEAR(m.CoverageWithout({0, 1}), 0.0, 1e-9);
  const RobotRecord& lost = m.robot(1);
  EXPECT_NEAR(lost.time_degraded_s, 2.0, 1e-9);  // Reports at 1 and 2 s, degraded until 3 s.
  EXPECT_NEAR(lost.worst_quality, 0.1, 1e-9);
  EXPECT_THAT(lost.first_lost_at, Optional(TimeFromSeconds(3.0)));
  EXPECT_NEAR(m.robot(0).worst_quality, 0.9, 1e-9);
  EXPECT_EQ(m.robot(0).time_degraded_s, 0.0);
}

TEST(MissionMonitorTest, DoneWhenTheTimeLimitPasses) {
  MissionMonitorOptions o = Options(1);
  o.time_limit = std::chrono::seconds(30);
  MissionMonitor m(Reachable(), o);
  ASSERT_THAT(m.OnRobotReport(Report(0, 0.0, RobotMode::kExploring)), IsOk());
  m.Start(TimeFromSeconds(1.0));
  m.OnClock(TimeFromSeconds(30.9));
  EXPECT_EQ(m.Done(), std::nullopt);
  m.OnClock(TimeFromSeconds(31.0));
  EXPECT_EQ(m.Done(), MissionEnd::kTimeLimit);
}

TEST(MissionMonitorTest, StaleReportsDoNotOverwriteNewerOnes) {
  MissionMonitor m(Reachable(), Options(1));
  ASSERT_THAT(m.OnRobotReport(Report(0, 2.0, RobotMode::kAborted, 0.0, 3.0)), IsOk());
  ASSERT_THAT(m.OnRobotReport(Report(0, 1.0, RobotMode::kExploring, 0.0, 2.0)), IsOk());
  EXPECT_EQ(m.robot(0).mode, RobotMode::kAborted);
  EXPECT_EQ(m.robot(0).distance_estimated, 3.0);
  EXPECT_THAT(m.robot(0).aborted_at, Optional(TimeFromSeconds(2.0)));
}

TEST(MissionMonitorTest, EstimatesArePairedWithTruthInterpolatedAtTheirStamps) {
  MissionMonitor m(Reachable(), Options(1));
  m.Start(Time());
  // Truth at 10 Hz moving along x at 1 m/s; estimates at 5 Hz, offset in stamp
  // by 50 ms and in position by a known error.
  for (int i = 0; i <= 20; ++i) {
    const double t = 0.1 * i;
    ASSERT_THAT(m.OnGroundTruth(0, {TimeFromSeconds(t), Pose2(t, 0.0, 0.0)}), IsOk());
  }
  const double errors[] = {0.0, 0.3, 0.0, 0.4};
  for (int i = 0; i < 4; ++i) {
    const double t = 0.05 + 0.2 * i;
    ASSERT_THAT(m.OnRobotReport(Report(0, t, RobotMode::kExploring, t + errors[i])), IsOk());
  }
  // An estimate after the last truth sample has nothing to compare with.
  ASSERT_THAT(m.OnRobotReport(Report(0, 2.5, RobotMode::kExploring, 2.5)), IsOk());

  const std::vector<TrajectoryPair> pairs = m.PairedTrajectory(0);
  ASSERT_EQ(pairs.size(), 4u);
  EXPECT_NEAR(pairs[1].truth.x(), 0.25, 1e-9);
  const TrajectoryError e = m.TrajectoryErrorOf(0);
  EXPECT_EQ(e.pairs, 4);
  EXPECT_NEAR(e.max, 0.4, 1e-9);
  EXPECT_NEAR(e.rmse, std::sqrt((0.09 + 0.16) / 4.0), 1e-9);
  EXPECT_NEAR(m.robot(0).distance_truth, 2.0, 1e-9);
}

TEST(MissionMonitorTest, TruthTooSparseIsNotInterpolated) {
  MissionMonitor m(Reachable(), Options(1));
  m.Start(Time());
  ASSERT_THAT(m.OnGroundTruth(0, {TimeFromSeconds(0.0), Pose2()}), IsOk());
  ASSERT_THAT(m.OnGroundTruth(0, {TimeFromSeconds(1.0), Pose2(1.0, 0.0, 0.0)}), IsOk());
  ASSERT_THAT(m.OnRobotReport(Report(0, 0.5, RobotMode::kExploring, 0.5)), IsOk());
  EXPECT_EQ(m.TrajectoryErrorOf(0).pairs, 0);
}

TEST(MissionMonitorTest, MovementAfterMeasuresHowFarTheRobotStillWent) {
  MissionMonitor m(Reachable(), Options(1));
  const double xs[] = {0.0, 0.2, 0.4, 0.45, 0.45, 0.44};
  for (int i = 0; i < 6; ++i) {
    ASSERT_THAT(m.OnGroundTruth(0, {TimeFromSeconds(0.1 * i), Pose2(xs[i], 0.0, 0.0)}), IsOk());
  }
  EXPECT_NEAR(m.MovementAfter(0, TimeFromSeconds(0.0)), 0.45, 1e-9);
  EXPECT_NEAR(m.MovementAfter(0, TimeFromSeconds(0.3)), 0.01, 1e-9);
  EXPECT_EQ(m.MovementAfter(0, TimeFromSeconds(9.0)), 0.0);
}

}  // namespace
}  // namespace cartomatic::mission
