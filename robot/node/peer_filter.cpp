#include "robot/node/peer_filter.h"

#include <cmath>

namespace cartomatic::node {

PeerFilterResult DropPeerReturns(const LaserScan& scan, const Pose2& sensor,
                                 std::span<const Eigen::Vector2d> peers,
                                 const PeerFilterOptions& options) {
  PeerFilterResult result{scan, 0};
  LaserScan& filtered = result.scan;
  const double r2 = options.radius * options.radius;
  for (size_t k = 0; k < filtered.ranges.size(); ++k) {
    if (!filtered.IsReturn(k)) continue;
    const double a = filtered.BeamAngle(k);
    const Eigen::Vector2d end = sensor * Eigen::Vector2d(filtered.ranges[k] * std::cos(a),
                                                         filtered.ranges[k] * std::sin(a));
    for (const Eigen::Vector2d& p : peers) {
      if ((end - p).squaredNorm() < r2) {
        filtered.ranges[k] = 0.0f;
        ++result.dropped;
        break;
      }
    }
  }
  return result;
}

}  // namespace cartomatic::node
