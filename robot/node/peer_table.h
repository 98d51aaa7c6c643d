// The other robots as this robot last heard of them: who is in the ranks. A
// peer that is silent, or whose DDS writer is gone, leaves them, so that the
// robots that remain take over its part of the building (paper §VII.B).
#ifndef CARTOMATIC_ROBOT_NODE_PEER_TABLE_H_
#define CARTOMATIC_ROBOT_NODE_PEER_TABLE_H_

#include <Eigen/Core>
#include <map>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/pose2.h"
#include "shared/core/time.h"

namespace cartomatic::node {

// What a peer says about itself (RobotState on the wire).
struct PeerState {
  int robot = 0;
  Time stamp{};
  Pose2 pose;
  RobotMode mode = RobotMode::kIdle;
  // As reported (RobotState), for the body's prediction (peer_filter.h).
  double linear_velocity = 0.0;   // m/s, signed.
  double angular_velocity = 0.0;  // rad/s.
  // Filled in by PeerTable: since when the peer has stayed within
  // PeerTableOptions::still_distance of where it stood then (its first state's
  // stamp if it never moved). Not on the wire.
  Time still_since{};
};

struct PeerTableOptions {
  double timeout = 3.0;  // A peer silent for this long (simulated s) leaves the ranks.
  // A peer that moves less than this (m) from where it stood stands still
  // (the estimate jitters by a few cm at rest).
  double still_distance = 0.10;
  // Issue 17 §4: a driving peer that has stood still this long (s) is an
  // obstacle in the node's plans (RobotNode::FleetView), not free space.
  double standing_time = 1.0;
};

// Pure bookkeeping: time is passed in. Not thread-safe; owned by the node's thread.
class PeerTable {
 public:
  PeerTable(int own_robot, const PeerTableOptions& options);

  // Keeps the newest state of each peer. The own robot's state (DDS delivers
  // it back) is ignored, so is one older than the stored state unless it is
  // more than a second older (the peer's clock restarted). Tracks since when
  // the peer stands still (PeerState::still_since).
  void Update(const PeerState& state);
  // The peer's writer is gone (DDS liveliness lost): out of the ranks until it
  // reports again.
  void MarkLost(int robot);

  // The peers not lost whose last state is at most options.timeout older than
  // `now`, by robot id.
  std::vector<PeerState> Active(Time now) const;

  // Moves every stored stamp by `shift` (the own clock restarted).
  void RebaseTime(Duration shift);

 private:
  struct Peer {
    PeerState state;
    bool lost = false;
    Eigen::Vector2d anchor = Eigen::Vector2d::Zero();  // Where it stood at state.still_since.
  };
  int own_;
  PeerTableOptions options_;
  std::map<int, Peer> peers_;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_PEER_TABLE_H_
