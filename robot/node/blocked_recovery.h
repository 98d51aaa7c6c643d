// A robot that commands motion but does not move — wedged against a door jamb
// (the simulator's bodies stop dead on contact, as a real one would against a
// wall), or held by a safety stop that does not clear — is backed off: straight
// away from the nearer obstacle, then the other way, then turning left, then
// right, one move per attempt, until it moves again. The robot re-plans after
// each move.
#ifndef CARTOMATIC_ROBOT_NODE_BLOCKED_RECOVERY_H_
#define CARTOMATIC_ROBOT_NODE_BLOCKED_RECOVERY_H_

#include <optional>

#include "robot/control/trajectory_follower.h"
#include "shared/core/distance_map.h"
#include "shared/core/pose2.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct BlockedRecoveryOptions {
  double blocked_timeout = 2.0;  // Commanding motion without moving for this long (s)...
  double speed = 0.10;           // ...backs off with this track speed (m/s)...
  double duration = 1.5;         // ...for this long (s).
};

struct RecoveryStep {
  // The back-off to command instead of the follower's command; nullopt: follow.
  std::optional<control::TrackCommand> command;
  bool replan = false;  // A back-off has just ended: plan again from where the robot is.
};

// Pure bookkeeping: time, pose and map are passed in. Not thread-safe; owned by
// the node's thread.
class BlockedRecovery {
 public:
  // REQUIRES: every option positive.
  explicit BlockedRecovery(const BlockedRecoveryOptions& options);

  // Every control step while the robot drives to a goal, with the SLAM pose,
  // the follower's command for this step and the own (fine) distance map,
  // borrowed for the call. A robot "moves" when it gets 5 cm or 0.15 rad from
  // where it last did; an idle or arrived command is not a command to move.
  RecoveryStep Update(Time now, const Pose2& pose, const control::TrackCommand& command,
                      const DistanceMap& distances);

  // The robot was stopped (no goal, mission over): a back-off in progress ends
  // without a re-plan. The next attempt continues the cycle.
  void Cancel();

  // Moves every deadline by `shift` (the own clock restarted).
  void RebaseTime(Duration shift);

  int recoveries() const { return recoveries_; }  // Back-offs started.

 private:
  control::TrackCommand BackOff() const;

  BlockedRecoveryOptions options_;
  Pose2 anchor_;               // Pose when the robot was last seen moving...
  Time anchor_stamp_{};        // ...and when.
  std::optional<Time> until_;  // End of the back-off in progress.
  int phase_ = 0;              // Cycles through away, back, turn left, turn right.
  double sign_ = -1.0;         // +1 forward, -1 backward: away from the nearer obstacle.
  int recoveries_ = 0;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_BLOCKED_RECOVERY_H_
