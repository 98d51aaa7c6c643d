// Robots see each other. A peer's body is not a wall: returns off it would stay
// in the map as obstacles after the peer has driven on, and in a doorway they
// block the way for everyone. So before a scan goes to SLAM, the returns that
// end near a peer's last reported position are dropped.
#ifndef CARTOMATIC_ROBOT_NODE_PEER_FILTER_H_
#define CARTOMATIC_ROBOT_NODE_PEER_FILTER_H_

#include <Eigen/Core>
#include <cstdint>
#include <span>

#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"

namespace cartomatic::node {

struct PeerFilterOptions {
  // Returns this close to a peer's reported position are off its body (m): half
  // its diagonal (0.18 m) plus 0.4 m/s over the 0.2 s between two RobotStates,
  // plus margin.
  double radius = 0.33;
};

struct PeerFilterResult {
  LaserScan scan;       // The input with the returns off peers set to 0.
  int64_t dropped = 0;  // Returns set to 0.
};

// Sets to 0 (the LIDAR's invalid reading) every return of `scan` that ends
// closer than options.radius to one of `peers`.
// REQUIRES: `sensor` is the LIDAR's pose in the frame of `peers` (the mission
// frame); scan.range_min > 0, so that 0 reads as no return.
PeerFilterResult DropPeerReturns(const LaserScan& scan, const Pose2& sensor,
                                 std::span<const Eigen::Vector2d> peers,
                                 const PeerFilterOptions& options = {});

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_PEER_FILTER_H_
