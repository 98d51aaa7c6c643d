// Robots see each other. A peer's body is not a wall: returns off it would stay
// in the map as obstacles after the peer has driven on, and in a doorway they
// block the way for everyone. So before a scan goes to SLAM, the returns that
// end near a peer's last reported position are dropped.
//
// Issue 17 §3: in lockstep a peer's RobotState is applied 0.5 s (fleet_delay)
// after its stamp, so that when it is applied does not depend on DDS delivery
// (docs/node.md "Inputs in simulated-time order"). By then a peer at 0.4 m/s
// has moved 0.2-0.3 m, past the fixed 0.33 m radius, and its body went into
// the map (mission_open_space: precision 0.887 against main's 0.974). So the
// body is predicted to the scan's time from the reported pose and velocities
// (constant-velocity unicycle motion, as a tracker's prediction step), and the
// radius grows by how far the peer can have strayed from that prediction
// since the report: a speed change bounded by the tracks' acceleration.
#ifndef CARTOMATIC_ROBOT_NODE_PEER_FILTER_H_
#define CARTOMATIC_ROBOT_NODE_PEER_FILTER_H_

#include <Eigen/Core>
#include <cstdint>
#include <span>

#include "robot/node/peer_table.h"
#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"

namespace cartomatic::node {

struct PeerFilterOptions {
  // Returns this close to a peer's reported position are off its body (m): half
  // its diagonal (0.18 m) plus 0.4 m/s over the 0.2 s between two RobotStates,
  // plus margin. For a predicted body (PredictPeerBody): the radius at age 0.
  double radius = 0.33;
  // How fast the peer's speed can drift from the reported one (m/s², the
  // tracks' ramp, robot/sim/minirex.h) and by how much at most (m/s).
  double max_acceleration = 1.0;
  double max_speed_change = 0.5;
  // The report is predicted forward at most this long (s); an older report
  // stays at that prediction while the radius keeps growing, up to max_radius.
  double max_prediction_age = 1.0;
  double max_radius = 0.9;
};

// Where a peer's body is at a time, as far as its last report tells.
struct PeerBody {
  Eigen::Vector2d centre;
  double radius = 0.0;  // m.
};

// The body of `peer` at time `at`: its reported pose moved on along its
// reported linear and angular velocity for age = at - peer.stamp (clamped to
// [0, max_prediction_age]); the radius options.radius plus the distance a speed
// drifting at max_acceleration (at most max_speed_change) covers in the age,
// capped at max_radius. A report stamped after `at` counts as age 0.
PeerBody PredictPeerBody(const PeerState& peer, Time at, const PeerFilterOptions& options = {});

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
// The same with a radius per body.
PeerFilterResult DropPeerReturns(const LaserScan& scan, const Pose2& sensor,
                                 std::span<const PeerBody> bodies);

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_PEER_FILTER_H_
