#include "robot/control/trajectory_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shared/core/status.h"

namespace cartomatic::control {
namespace {

// Samples searched ahead of the progress for the nearest one: enough for a
// control period at any speed, small enough not to skip a loop of the path.
constexpr size_t kProgressWindow = 100;

double MoveTowards(double from, double to, double step) {
  return from + std::clamp(to - from, -step, step);
}

}  // namespace

std::string_view FollowerStateName(FollowerState state) {
  switch (state) {
    case FollowerState::kIdle:
      return "idle";
    case FollowerState::kFollowing:
      return "following";
    case FollowerState::kTurningInPlace:
      return "turning_in_place";
    case FollowerState::kArrived:
      return "arrived";
    case FollowerState::kStoppedByMap:
      return "stopped_by_map";
    case FollowerState::kStoppedBySonar:
      return "stopped_by_sonar";
  }
  return "?";
}

TrajectoryFollower::TrajectoryFollower(const TrajectoryFollowerOptions& options)
    : options_(options) {
  CARTO_CHECK(options.lookahead > 0.0 && options.max_track_speed > 0.0 &&
              options.max_track_acceleration > 0.0 && options.track_separation > 0.0 &&
              options.skid_factor > 0.0);
}

void TrajectoryFollower::SetTrajectory(planning::Trajectory trajectory) {
  trajectory_ = std::move(trajectory);
  progress_ = 0;
  arrived_ = false;
}

TrackCommand TrajectoryFollower::ToTracks(double v, double w, FollowerState state) const {
  const double half = w * options_.track_separation / (2.0 * options_.skid_factor);
  TrackCommand c{v - half, v + half, state};
  const double peak = std::max(std::abs(c.left), std::abs(c.right));
  if (peak > options_.max_track_speed) {
    c.left *= options_.max_track_speed / peak;
    c.right *= options_.max_track_speed / peak;
  }
  return c;
}

TrackCommand TrajectoryFollower::Ramp(const TrackCommand& target, double dt) const {
  const double step = options_.max_track_acceleration * dt;
  return {MoveTowards(last_.left, target.left, step), MoveTowards(last_.right, target.right, step),
          target.state};
}

bool TrajectoryFollower::MapBlocks(const Pose2& pose, double v, double w,
                                   const DistanceMap& map) const {
  // Where the body centre goes while the command holds and then brakes.
  const double horizon = v / options_.max_track_acceleration + options_.stop_horizon;
  const double step = std::max(0.01, 0.5 * map.limits().resolution() / std::max(v, 1e-3));
  for (double t = 0.0; t <= horizon + 1e-9; t += step) {
    const double theta = pose.theta() + w * t;
    const Eigen::Vector2d p =
        std::abs(w) < 1e-6
            ? Eigen::Vector2d(pose.translation() +
                              v * t * Eigen::Vector2d(pose.cos_theta(), pose.sin_theta()))
            : Eigen::Vector2d(pose.translation() +
                              v / w *
                                  Eigen::Vector2d(std::sin(theta) - pose.sin_theta(),
                                                  pose.cos_theta() - std::cos(theta)));
    if (map.Interpolate(p) < options_.stop_clearance) return true;
  }
  return false;
}

TrackCommand TrajectoryFollower::Update(const Pose2& pose, double dt,
                                        const DistanceMap* distance_map,
                                        std::optional<double> front_range) {
  CARTO_CHECK(dt > 0.0);
  if (trajectory_.empty() || arrived_) {
    last_ = {0.0, 0.0, trajectory_.empty() ? FollowerState::kIdle : FollowerState::kArrived};
    return last_;
  }
  const Eigen::Vector2d here = pose.translation();
  // Progress: the nearest sample in a window ahead, never going back.
  double best = std::numeric_limits<double>::infinity();
  const size_t end = std::min(trajectory_.size(), progress_ + kProgressWindow);
  for (size_t i = progress_; i < end; ++i) {
    const double d = (trajectory_[i].pose.translation() - here).squaredNorm();
    if (d < best) {
      best = d;
      progress_ = i;
    }
  }
  const planning::TrajectoryPoint& goal = trajectory_.back();
  const double to_goal = (goal.pose.translation() - here).norm();
  if (to_goal < options_.goal_tolerance) {
    arrived_ = true;
    last_ = {0.0, 0.0, FollowerState::kArrived};
    return last_;
  }
  // Look-ahead point: the first sample at least `lookahead` away, else the end.
  size_t target = trajectory_.size() - 1;
  for (size_t i = progress_; i < trajectory_.size(); ++i) {
    if ((trajectory_[i].pose.translation() - here).norm() >= options_.lookahead) {
      target = i;
      break;
    }
  }
  const Eigen::Vector2d local = pose.inverse() * trajectory_[target].pose.translation();
  const double bearing = std::atan2(local.y(), local.x());

  TrackCommand command;
  if (std::abs(bearing) > options_.turn_in_place_angle) {
    const double w =
        std::clamp(options_.turn_gain * bearing, -options_.max_turn_rate, options_.max_turn_rate);
    command = ToTracks(0.0, w, FollowerState::kTurningInPlace);
  } else {
    // The plan's speed, at least the floor, and slow enough to stop at the end.
    const double braking =
        std::sqrt(2.0 * options_.max_track_acceleration * std::max(0.0, to_goal));
    const double v = std::min({std::max(trajectory_[progress_].v, options_.min_speed), braking,
                               options_.max_track_speed});
    const double curvature = 2.0 * local.y() / std::max(local.squaredNorm(), 1e-9);
    command = ToTracks(v, curvature * v, FollowerState::kFollowing);
    // The twist actually commanded, after scaling to the limit.
    const double cv = 0.5 * (command.left + command.right);
    const double cw =
        options_.skid_factor * (command.right - command.left) / options_.track_separation;
    const double braking_distance = cv * cv / (2.0 * options_.max_track_acceleration);
    if (front_range && *front_range < braking_distance + options_.sonar_margin) {
      last_ = {0.0, 0.0, FollowerState::kStoppedBySonar};
      return last_;
    }
    if (distance_map != nullptr && MapBlocks(pose, cv, cw, *distance_map)) {
      last_ = {0.0, 0.0, FollowerState::kStoppedByMap};
      return last_;
    }
  }
  last_ = Ramp(command, dt);
  return last_;
}

}  // namespace cartomatic::control
