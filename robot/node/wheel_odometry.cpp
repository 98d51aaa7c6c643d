#include "robot/node/wheel_odometry.h"

#include <algorithm>
#include <cmath>

namespace cartomatic::node {
namespace {

// Constant speeds over dt, integrated at the mid-point heading.
Pose2 Advance(const Pose2& pose, double v, double w, double dt) {
  const double mid = pose.theta() + 0.5 * w * dt;
  return Pose2(pose.x() + v * dt * std::cos(mid), pose.y() + v * dt * std::sin(mid),
               NormalizeAngle(pose.theta() + w * dt));
}

}  // namespace

void WheelOdometry::Add(const TrackOdometry& reading) {
  const double v = 0.5 * (reading.left_speed + reading.right_speed);
  const double w = (reading.right_speed - reading.left_speed) / options_.track_separation;
  if (samples_.empty()) {
    samples_.push_back({reading.stamp, Pose2(), v, w});
    return;
  }
  const Sample& last = samples_.back();
  if (reading.stamp <= last.stamp) {
    // Clock restart (or a duplicate): continue from the last pose, new time line.
    const Pose2 pose = last.pose;
    samples_.clear();
    samples_.push_back({reading.stamp, pose, v, w});
    return;
  }
  // The speeds are measured over the period that ends with this reading.
  const double dt = ToSeconds(reading.stamp - last.stamp);
  samples_.push_back({reading.stamp, Advance(last.pose, v, w, dt), v, w});
  while (samples_.size() > 2 &&
         ToSeconds(reading.stamp - samples_.front().stamp) > options_.history) {
    samples_.pop_front();
  }
}

std::optional<Pose2> WheelOdometry::At(Time stamp) const {
  if (samples_.empty() || stamp < samples_.front().stamp) return std::nullopt;
  const Sample& last = samples_.back();
  if (stamp >= last.stamp) {
    const double ahead = ToSeconds(stamp - last.stamp);
    if (ahead > options_.max_extrapolation) return std::nullopt;
    return Advance(last.pose, last.v, last.w, ahead);
  }
  // First sample at or after the stamp; the motion up to it ran at its speeds.
  const auto next = std::lower_bound(samples_.begin(), samples_.end(), stamp,
                                     [](const Sample& s, Time t) { return s.stamp < t; });
  if (next->stamp == stamp) return next->pose;
  const Sample& before = *std::prev(next);
  return Advance(before.pose, next->v, next->w, ToSeconds(stamp - before.stamp));
}

std::optional<Eigen::Vector2d> WheelOdometry::Speeds(Time now) const {
  if (samples_.empty()) return std::nullopt;
  const Sample& last = samples_.back();
  if (std::abs(ToSeconds(now - last.stamp)) > options_.max_extrapolation) return std::nullopt;
  return Eigen::Vector2d(last.v, last.w);
}

}  // namespace cartomatic::node
