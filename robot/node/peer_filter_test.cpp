#include "robot/node/peer_filter.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace cartomatic::node {
namespace {

// MiniRex is a 0.25 m square.
constexpr double kHalfSide = 0.125;

// A LIDAR at the origin of its frame, ±90° in 0.5° steps, facing a wall at
// x = 3 m; a peer's body centred at (peer_x, 0) when peer_x > 0.
LaserScan Scene(double peer_x) {
  LaserScan scan;
  scan.angle_min = -std::numbers::pi / 2;
  scan.angle_increment = std::numbers::pi / 360;
  scan.range_min = 0.1;
  scan.range_max = 8.0;
  for (int k = 0; k <= 360; ++k) {
    const double a = scan.BeamAngle(k);
    double range = scan.range_max;
    if (std::cos(a) > 3.0 / scan.range_max) range = 3.0 / std::cos(a);  // The wall.
    const double front = peer_x - kHalfSide;
    if (peer_x > 0.0 && std::abs(front * std::tan(a)) <= kHalfSide && std::cos(a) > 0.0) {
      range = front / std::cos(a);  // The peer's front face hides the wall.
    }
    scan.ranges.push_back(static_cast<float>(range));
  }
  return scan;
}

// Beams of Scene(peer_x) that end on the peer's body.
std::vector<bool> OnPeer(const LaserScan& scan, double peer_x) {
  std::vector<bool> on(scan.ranges.size());
  for (size_t k = 0; k < on.size(); ++k) on[k] = scan.ranges[k] < peer_x;
  return on;
}

TEST(PeerFilterTest, DropsExactlyTheBeamsOnAPeerOneMetreAheadAndKeepsTheWallBehind) {
  const LaserScan scan = Scene(1.0);
  const std::vector<bool> on_peer = OnPeer(scan, 1.0);
  const std::vector<Eigen::Vector2d> peers = {Eigen::Vector2d(1.0, 0.0)};
  const PeerFilterResult result = DropPeerReturns(scan, Pose2(), peers);

  int64_t expected = 0;
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    if (on_peer[k]) {
      ++expected;
      EXPECT_EQ(result.scan.ranges[k], 0.0f) << "beam " << k;
      EXPECT_FALSE(result.scan.IsReturn(k));
    } else {
      EXPECT_EQ(result.scan.ranges[k], scan.ranges[k]) << "beam " << k;
    }
  }
  // The body spans 2 atan(0.125 / 0.875) = 16.3°: 33 beams at 0.5°.
  EXPECT_EQ(expected, 33);
  EXPECT_EQ(result.dropped, expected);
  // The wall beside the peer is still there.
  EXPECT_TRUE(result.scan.IsReturn(180 + 20));
  EXPECT_NEAR(result.scan.ranges[180 + 20], 3.0 / std::cos(10.0 * std::numbers::pi / 180), 1e-5);
}

TEST(PeerFilterTest, WorksInTheMissionFrame) {
  // The same scene, the LIDAR at (2, 1) facing +y: the peer is at (2, 2).
  const LaserScan scan = Scene(1.0);
  const Pose2 sensor(2.0, 1.0, std::numbers::pi / 2);
  const std::vector<Eigen::Vector2d> peers = {sensor * Eigen::Vector2d(1.0, 0.0)};
  const PeerFilterResult in_mission_frame = DropPeerReturns(scan, sensor, peers);
  const std::vector<Eigen::Vector2d> ahead = {Eigen::Vector2d(1.0, 0.0)};
  EXPECT_EQ(in_mission_frame.scan.ranges, DropPeerReturns(scan, Pose2(), ahead).scan.ranges);
  EXPECT_EQ(in_mission_frame.dropped, 33);
}

TEST(PeerFilterTest, APeerThatIsNotThereDropsNothing) {
  // The peer has driven on since its last state: only the wall is seen.
  const LaserScan scan = Scene(0.0);
  const std::vector<Eigen::Vector2d> peers = {Eigen::Vector2d(1.0, 0.0),
                                              Eigen::Vector2d(2.6, 3.0)};  // 0.4 m off the wall.
  const PeerFilterResult result = DropPeerReturns(scan, Pose2(), peers);
  EXPECT_EQ(result.dropped, 0);
  EXPECT_EQ(result.scan.ranges, scan.ranges);
}

TEST(PeerFilterTest, TheRadiusIsAnOption) {
  const LaserScan scan = Scene(0.0);
  // A peer standing 0.2 m in front of the wall, straight ahead: a larger radius
  // reaches the wall behind it.
  const std::vector<Eigen::Vector2d> peers = {Eigen::Vector2d(2.8, 0.0)};
  EXPECT_EQ(DropPeerReturns(scan, Pose2(), peers, PeerFilterOptions{.radius = 0.1}).dropped, 0);
  EXPECT_GT(DropPeerReturns(scan, Pose2(), peers, PeerFilterOptions{.radius = 0.33}).dropped, 0);
}

// Issue 17 §3: the body predicted to the scan's time.
PeerState Peer(double x, double theta, double v, double w, double stamp_s) {
  PeerState p;
  p.robot = 1;
  p.stamp = Time() + FromSeconds(stamp_s);
  p.pose = Pose2(x, 0.0, theta);
  p.linear_velocity = v;
  p.angular_velocity = w;
  return p;
}

TEST(PeerFilterTest, APeerReportedHalfASecondAgoIsWhereItsSpeedTookIt) {
  // At x = 0.6 m 0.5 s ago, driving +x at 0.4 m/s: now at 0.8 m.
  const PeerBody body = PredictPeerBody(Peer(0.6, 0.0, 0.4, 0.0, 10.0), Time() + FromSeconds(10.5));
  EXPECT_NEAR(body.centre.x(), 0.8, 1e-9);
  EXPECT_NEAR(body.centre.y(), 0.0, 1e-9);
  // The radius: 0.33 m plus a speed error ramping at 1 m/s² up to 0.5 m/s over
  // 0.5 s: 0.5 * 1 * 0.5² = 0.125 m.
  EXPECT_NEAR(body.radius, 0.455, 1e-9);
}

TEST(PeerFilterTest, ThePredictedBodyDropsThePeersReturnsWhereTheStaleReportMissesThem) {
  // The body 1 m ahead (Scene(1.0)), reported 1 s ago at 0.4 m driving at 0.6 m/s.
  const LaserScan scan = Scene(1.0);
  const PeerState report = Peer(0.4, 0.0, 0.6, 0.0, 10.0);
  const Time now = Time() + FromSeconds(11.0);
  PeerFilterOptions exact;  // No drift: the prediction's own radius.
  exact.max_acceleration = 0.0;
  const PeerBody body = PredictPeerBody(report, now, exact);
  EXPECT_DOUBLE_EQ(body.radius, 0.33);
  EXPECT_EQ(DropPeerReturns(scan, Pose2(), std::vector<PeerBody>{body}).dropped, 33);
  // At the reported place the filter misses the body.
  const std::vector<PeerBody> stale = {PeerBody{Eigen::Vector2d(0.4, 0.0), 0.33}};
  EXPECT_EQ(DropPeerReturns(scan, Pose2(), stale).dropped, 0);
  // With the drift the wider body still drops them, and the wall 2 m behind stays.
  const PeerFilterResult wide =
      DropPeerReturns(scan, Pose2(), std::vector<PeerBody>{PredictPeerBody(report, now)});
  EXPECT_EQ(wide.dropped, 33);
}

TEST(PeerFilterTest, ATurningPeerIsPredictedAlongItsArc) {
  // A quarter turn of radius 1 m: from (0, 0) heading +x to (1, 1).
  const double w = std::numbers::pi / 2;  // rad/s, 1 s.
  PeerFilterOptions options;
  options.max_prediction_age = 2.0;
  const PeerBody body =
      PredictPeerBody(Peer(0.0, 0.0, w, w, 0.0), Time() + FromSeconds(1.0), options);
  EXPECT_NEAR(body.centre.x(), 1.0, 1e-9);
  EXPECT_NEAR(body.centre.y(), 1.0, 1e-9);
}

TEST(PeerFilterTest, AnOldReportIsNotPredictedFurtherAndItsRadiusIsCapped) {
  const PeerFilterOptions options;  // At most 1 s ahead, radius at most 0.9 m.
  const PeerBody one = PredictPeerBody(Peer(0.0, 0.0, 0.4, 0.0, 0.0), Time() + FromSeconds(1.0));
  const PeerBody two = PredictPeerBody(Peer(0.0, 0.0, 0.4, 0.0, 0.0), Time() + FromSeconds(2.0));
  EXPECT_NEAR(one.centre.x(), 0.4, 1e-9);
  EXPECT_NEAR(two.centre.x(), 0.4, 1e-9);
  // 0.33 + 0.125 (the ramp's 0.5 s) + 0.5 * 0.5 = 0.705 m after 1 s.
  EXPECT_NEAR(one.radius, 0.705, 1e-9);
  EXPECT_DOUBLE_EQ(two.radius, options.max_radius);
  // A report stamped after the scan: where it says, at the base radius.
  const PeerBody ahead = PredictPeerBody(Peer(0.5, 0.0, 0.4, 0.0, 3.0), Time() + FromSeconds(2.0));
  EXPECT_NEAR(ahead.centre.x(), 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(ahead.radius, 0.33);
}

}  // namespace
}  // namespace cartomatic::node
