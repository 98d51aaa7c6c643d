#include "robot/node/peer_filter.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cartomatic::node {

PeerBody PredictPeerBody(const PeerState& peer, Time at, const PeerFilterOptions& options) {
  const double age = std::max(0.0, ToSeconds(at) - ToSeconds(peer.stamp));
  const double tau = std::min(age, options.max_prediction_age);
  const double theta = peer.pose.theta();
  const double v = peer.linear_velocity;
  const double w = peer.angular_velocity;
  Eigen::Vector2d shift;
  if (std::abs(w * tau) < 1e-6) {
    shift = v * tau * Eigen::Vector2d(std::cos(theta), std::sin(theta));
  } else {  // Along the arc of radius v / w.
    const double r = v / w;
    shift = Eigen::Vector2d(r * (std::sin(theta + w * tau) - std::sin(theta)),
                            r * (std::cos(theta) - std::cos(theta + w * tau)));
  }
  // The distance a speed error e(t) = min(a t, dv) covers over the age.
  const double a = options.max_acceleration;
  const double dv = options.max_speed_change;
  const double ramp = a > 0.0 ? std::min(age, dv / a) : 0.0;
  const double drift = a > 0.0 ? 0.5 * a * ramp * ramp + dv * (age - ramp) : 0.0;
  return PeerBody{peer.pose.translation() + shift,
                  std::min(options.radius + drift, std::max(options.radius, options.max_radius))};
}

PeerFilterResult DropPeerReturns(const LaserScan& scan, const Pose2& sensor,
                                 std::span<const Eigen::Vector2d> peers,
                                 const PeerFilterOptions& options) {
  std::vector<PeerBody> bodies;
  bodies.reserve(peers.size());
  for (const Eigen::Vector2d& p : peers) bodies.push_back(PeerBody{p, options.radius});
  return DropPeerReturns(scan, sensor, bodies);
}

PeerFilterResult DropPeerReturns(const LaserScan& scan, const Pose2& sensor,
                                 std::span<const PeerBody> bodies) {
  PeerFilterResult result{scan, 0};
  LaserScan& filtered = result.scan;
  for (size_t k = 0; k < filtered.ranges.size(); ++k) {
    if (!filtered.IsReturn(k)) continue;
    const double a = filtered.BeamAngle(k);
    const Eigen::Vector2d end = sensor * Eigen::Vector2d(filtered.ranges[k] * std::cos(a),
                                                         filtered.ranges[k] * std::sin(a));
    for (const PeerBody& b : bodies) {
      if ((end - b.centre).squaredNorm() < b.radius * b.radius) {
        filtered.ranges[k] = 0.0f;
        ++result.dropped;
        break;
      }
    }
  }
  return result;
}

}  // namespace cartomatic::node
