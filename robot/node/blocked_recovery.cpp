#include "robot/node/blocked_recovery.h"

#include <cmath>

#include "shared/core/status.h"

namespace cartomatic::node {

BlockedRecovery::BlockedRecovery(const BlockedRecoveryOptions& options) : options_(options) {
  CARTO_CHECK(options_.blocked_timeout > 0.0 && options_.speed > 0.0 && options_.duration > 0.0);
}

control::TrackCommand BlockedRecovery::BackOff() const {
  const double v = options_.speed;
  const double turn = options_.speed;
  // Straight moves first, towards more clearance and then the other way (a
  // wedged body cannot turn: its corners sweep 0.18 m), then turns.
  switch (phase_ % 4) {
    case 0:
      return control::TrackCommand{sign_ * v, sign_ * v, control::FollowerState::kStoppedByMap};
    case 1:
      return control::TrackCommand{-sign_ * v, -sign_ * v, control::FollowerState::kStoppedByMap};
    case 2:
      return control::TrackCommand{-turn, turn, control::FollowerState::kTurningInPlace};
    default:
      return control::TrackCommand{turn, -turn, control::FollowerState::kTurningInPlace};
  }
}

RecoveryStep BlockedRecovery::Update(Time now, const Pose2& pose,
                                     const control::TrackCommand& command,
                                     const DistanceMap& distances) {
  if (until_) {
    if (now < *until_) return RecoveryStep{BackOff(), false};
    until_.reset();
    ++phase_;
    anchor_ = pose;
    anchor_stamp_ = now;
    return RecoveryStep{std::nullopt, true};
  }
  const bool moved = (pose.translation() - anchor_.translation()).norm() > 0.05 ||
                     std::abs(NormalizeAngle(pose.theta() - anchor_.theta())) > 0.15;
  const bool idle = command.state == control::FollowerState::kIdle ||
                    command.state == control::FollowerState::kArrived;
  if (moved || idle || anchor_stamp_ == Time()) {
    anchor_ = pose;
    anchor_stamp_ = now;
    if (moved) phase_ = 0;
    return RecoveryStep{};
  }
  if (ToSeconds(now) - ToSeconds(anchor_stamp_) < options_.blocked_timeout) return RecoveryStep{};
  ++recoveries_;
  until_ = now + FromSeconds(options_.duration);
  // Forward or backward, whichever leads away from the nearest obstacle in the
  // own (fine) distance map.
  const Eigen::Vector2d heading(pose.cos_theta(), pose.sin_theta());
  const double ahead = distances.Interpolate(pose.translation() + 0.1 * heading);
  const double behind = distances.Interpolate(pose.translation() - 0.1 * heading);
  sign_ = ahead > behind ? 1.0 : -1.0;
  return Update(now, pose, command, distances);
}

void BlockedRecovery::Cancel() { until_.reset(); }

void BlockedRecovery::RebaseTime(Duration shift) {
  if (anchor_stamp_ != Time()) anchor_stamp_ += shift;
  if (until_) *until_ += shift;
}

}  // namespace cartomatic::node
