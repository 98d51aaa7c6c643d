#include "robot/node/localisation_monitor.h"

#include <gtest/gtest.h>

#include <chrono>

namespace cartomatic::node {
namespace {

LocalisationEvidence Good(int k) {
  LocalisationEvidence e;
  e.stamp = TimeFromSeconds(0.025 * k);
  e.points = 600;
  e.known_points = 500;
  e.match_score = 0.015;
  e.near_fraction = 0.95;
  e.translation_slope = 0.4;
  e.odometry_offset = Eigen::Vector2d(0.003, -0.002);
  e.odometry_turn = 0.001;
  return e;
}

LocalisationEvidence OffTheMap(int k) {
  LocalisationEvidence e = Good(k);
  e.match_score = 0.21;
  e.near_fraction = 0.15;
  return e;
}

LocalisationEvidence Weak(int k, Eigen::Vector2d offset = Eigen::Vector2d(0.002, 0.0)) {
  LocalisationEvidence e = Good(k);
  e.known_points = 20;  // An open hall: most returns out of range or on new ground.
  e.odometry_offset = offset;
  return e;
}

TEST(LocalisationMonitorTest, GoodScansStayOkWithHighQuality) {
  LocalisationMonitor m;
  for (int k = 0; k < 200; ++k) EXPECT_EQ(m.Observe(Good(k)).state, LocalisationState::kOk);
  EXPECT_GT(m.assessment().quality, 0.9);
  EXPECT_EQ(m.losses(), 0);
}

TEST(LocalisationMonitorTest, LostAfterExactlyLostAfterBadScansInARow) {
  LocalisationMonitorOptions o;
  o.lost_after = 12;
  LocalisationMonitor m(o);
  for (int k = 0; k < 50; ++k) m.Observe(Good(k));
  for (int k = 50; k < 61; ++k) {
    EXPECT_EQ(m.Observe(OffTheMap(k)).state, LocalisationState::kDegraded) << k;
  }
  const LocalisationAssessment& a = m.Observe(OffTheMap(61));
  EXPECT_EQ(a.state, LocalisationState::kLost);
  EXPECT_TRUE(a.changed);
  EXPECT_NE(a.reason.find("off the map"), std::string::npos) << a.reason;
  EXPECT_EQ(m.losses(), 1);
  EXPECT_EQ(m.lost_since(), TimeFromSeconds(0.025 * 61));
  EXPECT_LT(a.quality, 0.5);
}

TEST(LocalisationMonitorTest, AFewBadScansDegradeThenGoodScansRecover) {
  LocalisationMonitorOptions o;
  o.recover_after = 20;
  LocalisationMonitor m(o);
  int k = 0;
  for (; k < 50; ++k) m.Observe(Good(k));
  for (int i = 0; i < 5; ++i, ++k) m.Observe(OffTheMap(k));
  EXPECT_EQ(m.state(), LocalisationState::kDegraded);
  for (int i = 0; i < 19; ++i, ++k) {
    EXPECT_EQ(m.Observe(Good(k)).state, LocalisationState::kDegraded);
  }
  EXPECT_EQ(m.Observe(Good(k)).state, LocalisationState::kOk);
  EXPECT_EQ(m.losses(), 0);
}

TEST(LocalisationMonitorTest, BadScansInterruptedByGoodOnesNeverMakeItLost) {
  LocalisationMonitor m;
  for (int k = 0; k < 1000; ++k) m.Observe(k % 10 < 8 ? OffTheMap(k) : Good(k));
  EXPECT_NE(m.state(), LocalisationState::kLost);
}

TEST(LocalisationMonitorTest, WeakScansDegradeButDoNotLoseWhileTheWheelsAgree) {
  LocalisationMonitorOptions o;
  o.degraded_after = 40;
  LocalisationMonitor m(o);
  int k = 0;
  for (; k < 39; ++k) EXPECT_EQ(m.Observe(Weak(k)).state, LocalisationState::kOk);
  EXPECT_EQ(m.Observe(Weak(k++)).state, LocalisationState::kDegraded);
  // Small offsets with alternating signs (noise): no slide however long.
  for (int i = 0; i < 4000; ++i, ++k) {
    const double s = (k % 2) ? 1.0 : -1.0;
    m.Observe(Weak(k, Eigen::Vector2d(0.01 * s, 0.004 * s)));
  }
  EXPECT_EQ(m.state(), LocalisationState::kDegraded);
}

TEST(LocalisationMonitorTest, AnEstimateSlidingAwayFromTheWheelsIsLost) {
  LocalisationMonitorOptions o;
  o.max_weak_slide = 1.0;
  LocalisationMonitor m(o);
  int k = 0;
  // 3 mm per scan along +x (0.12 m/s at 40 Hz, 0.36 m in any 3 s: no jump):
  // past 1 m after 334 scans.
  for (; k < 330; ++k) m.Observe(Weak(k, Eigen::Vector2d(0.003, 0.0)));
  EXPECT_EQ(m.state(), LocalisationState::kDegraded);
  for (; k < 340; ++k) m.Observe(Weak(k, Eigen::Vector2d(0.003, 0.0)));
  EXPECT_EQ(m.state(), LocalisationState::kLost);
  EXPECT_NE(m.assessment().reason.find("slid"), std::string::npos) << m.assessment().reason;
}

TEST(LocalisationMonitorTest, AJumpToAPlaceThatMatchesWellIsStillALoss) {
  LocalisationMonitor m;
  int k = 0;
  for (; k < 50; ++k) m.Observe(Good(k));
  LocalisationEvidence jump = Good(k++);
  jump.odometry_offset = Eigen::Vector2d(1.2, -1.4);  // A false match in a repeated corridor.
  m.Observe(jump);
  EXPECT_TRUE(m.lost());
  EXPECT_NE(m.assessment().reason.find("jumped"), std::string::npos) << m.assessment().reason;
}

TEST(LocalisationMonitorTest, AJumpBelowMaxJumpThatTheEstimateHoldsIsALoss) {
  // A kidnap onto a look-alike place 0.38 m from the wheels' track (the
  // sub-cell front end in node_kidnap_test): one scan jumps, the next ones
  // match perfectly there. Under max_jump, but held for lost_after scans.
  LocalisationMonitorOptions o;
  o.lost_after = 12;
  LocalisationMonitor m(o);
  int k = 0;
  for (; k < 50; ++k) m.Observe(Good(k));
  LocalisationEvidence jump = Good(k++);
  jump.odometry_offset = Eigen::Vector2d(-0.30, 0.22);  // Against Good()'s drift: no max_jump.
  EXPECT_EQ(m.Observe(jump).state, LocalisationState::kDegraded);
  for (int i = 0; i < 10; ++i, ++k) {
    EXPECT_EQ(m.Observe(Good(k)).state, LocalisationState::kDegraded) << i;
    EXPECT_EQ(m.assessment().last, ScanVerdict::kBad) << "held: in doubt, not inserted";
  }
  EXPECT_EQ(m.Observe(Good(k)).state, LocalisationState::kLost);
  EXPECT_NE(m.assessment().reason.find("held"), std::string::npos) << m.assessment().reason;
}

TEST(LocalisationMonitorTest, AJumpTheEstimateComesBackFromIsNoLoss) {
  LocalisationMonitor m;
  int k = 0;
  for (; k < 50; ++k) m.Observe(Good(k));
  LocalisationEvidence jump = Good(k++);
  jump.odometry_offset = Eigen::Vector2d(0.3, 0.0);
  m.Observe(jump);
  LocalisationEvidence back = Good(k++);
  back.odometry_offset = Eigen::Vector2d(-0.29, 0.0);  // A glitch of one scan, undone.
  m.Observe(back);
  EXPECT_EQ(m.assessment().last, ScanVerdict::kBad) << "the scan back is itself a jump";
  for (int i = 0; i < 40; ++i, ++k) m.Observe(Good(k));
  EXPECT_EQ(m.state(), LocalisationState::kOk);
  EXPECT_EQ(m.losses(), 0);
}

TEST(LocalisationMonitorTest, SmallCorrectionsOfTheWheelsAreNoJump) {
  LocalisationMonitor m;
  // 5 mm per scan the same way (0.2 m/s of track slip corrected by the
  // matcher): 0.6 m over 3 s would be too much; 2 mm (0.24 m) is not.
  for (int k = 0; k < 2000; ++k) {
    LocalisationEvidence e = Good(k);
    e.odometry_offset = Eigen::Vector2d(0.002, 0.0);
    m.Observe(e);
  }
  EXPECT_EQ(m.state(), LocalisationState::kOk);
}

TEST(LocalisationMonitorTest, AJumpFromTheWheelsIsABadScan) {
  LocalisationMonitor m;
  LocalisationEvidence e = Good(0);
  std::string why;
  e.odometry_offset = Eigen::Vector2d(0.3, 0.1);
  EXPECT_EQ(m.Classify(e, &why), ScanVerdict::kBad);
  EXPECT_NE(why.find("from the wheels"), std::string::npos);
  e = Good(0);
  e.odometry_turn = -0.5;
  EXPECT_EQ(m.Classify(e, &why), ScanVerdict::kBad);
  e = Good(0);
  e.translation_slope = 0.02;  // A corridor: weakly constrained, not bad.
  EXPECT_EQ(m.Classify(e, &why), ScanVerdict::kWeak);
  e = Good(0);
  e.odometry_offset.reset();  // No wheels (prediction "none"): judged on the map alone.
  EXPECT_EQ(m.Classify(e, &why), ScanVerdict::kGood);
}

TEST(LocalisationMonitorTest, LostStaysLostUntilRelocalisedThenRecovers) {
  LocalisationMonitorOptions o;
  o.recover_after = 10;
  LocalisationMonitor m(o);
  int k = 0;
  for (; k < 30; ++k) m.Observe(OffTheMap(k));
  ASSERT_TRUE(m.lost());
  for (int i = 0; i < 100; ++i, ++k) m.Observe(Good(k));
  EXPECT_TRUE(m.lost()) << "only an accepted relocalisation ends a loss";
  m.Relocalised();
  EXPECT_EQ(m.state(), LocalisationState::kDegraded);
  EXPECT_FALSE(m.lost_since().has_value());
  for (int i = 0; i < 10; ++i, ++k) m.Observe(Good(k));
  EXPECT_EQ(m.state(), LocalisationState::kOk);
  EXPECT_EQ(m.losses(), 1);
}

TEST(LocalisationMonitorTest, ValidationNamesTheBadOption) {
  LocalisationMonitorOptions o;
  EXPECT_TRUE(ValidateLocalisationMonitorOptions(o).ok());
  o.lost_after = 0;
  EXPECT_NE(ValidateLocalisationMonitorOptions(o).message().find("lost_after"), std::string::npos);
  o = {};
  o.bad_near_fraction = 0.7;
  EXPECT_NE(ValidateLocalisationMonitorOptions(o).message().find("bad_near_fraction"),
            std::string::npos);
  o = {};
  o.good_score = 0.0;
  EXPECT_NE(ValidateLocalisationMonitorOptions(o).message().find("good_score"), std::string::npos);
}

TEST(MapAgreementTest, SortsPointsIntoNearContradictingAndUnknown) {
  // A 4 x 4 m grid at 0.05 m: a wall along x = 2, free space seen left of it.
  OccupancyGrid grid = OccupancyGrid::Covering(0.05, {0.0, 0.0}, {4.0, 4.0});
  Grid2D<uint8_t> walls(grid.limits(), 0);
  for (int j = 0; j < grid.limits().height(); ++j) {
    for (int i = 0; i < grid.limits().width(); ++i) {
      const Eigen::Vector2d p = grid.limits().CellCenter(CellIndex(i, j));
      const bool wall = std::abs(p.x() - 2.0) < 0.03;
      if (p.x() < 2.1) grid.Update(CellIndex(i, j), wall ? 3.5 : -2.0);
      if (wall) walls.at(i, j) = 1;
    }
  }
  const DistanceMap distances = DistanceMap::ComputeExact(walls, 0.3);
  const std::vector<Eigen::Vector2f> points = {
      {2.0f, 1.0f}, {2.05f, 2.0f}, {1.0f, 1.0f}, {0.5f, 3.0f}, {3.5f, 2.0f}};
  const MapAgreement a = MeasureMapAgreement(grid, distances, points, Pose2(), 0.10);
  EXPECT_EQ(a.near, 2);
  EXPECT_EQ(a.contradicting, 2);
  EXPECT_EQ(a.unknown, 1);
  EXPECT_DOUBLE_EQ(a.near_fraction(), 0.5);
}

}  // namespace
}  // namespace cartomatic::node
