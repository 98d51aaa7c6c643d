#include "robot/sim/minirex.h"

#include <algorithm>
#include <cmath>

#include "robot/sim/geometry.h"
#include "shared/core/status.h"

namespace cartomatic::sim {

BodyTwist TrackKinematics(const TrackSpeeds& ground, const MiniRexOptions& options) {
  return BodyTwist{0.5 * (ground.left + ground.right),
                   options.skid_factor * (ground.right - ground.left) / options.track_separation};
}

Pose2 IntegrateTwist(const Pose2& pose, const BodyTwist& twist, double dt) {
  const double dtheta = twist.angular * dt;
  const double distance = twist.linear * dt;
  // Chord of the arc in the body frame; the straight-line limit for small turns.
  double dx, dy;
  if (std::abs(dtheta) < 1e-9) {
    dx = distance;
    dy = 0.5 * distance * dtheta;
  } else {
    const double radius = distance / dtheta;
    dx = radius * std::sin(dtheta);
    dy = radius * (1.0 - std::cos(dtheta));
  }
  return pose * Pose2(dx, dy, dtheta);
}

TrackSpeeds RampTrackSpeeds(const TrackSpeeds& current, const TrackSpeeds& target, double dt,
                            const MiniRexOptions& options) {
  const double vmax = options.max_track_speed;
  const double dv = options.max_track_acceleration * dt;
  const auto ramp = [&](double from, double to) {
    to = std::clamp(to, -vmax, vmax);
    return from + std::clamp(to - from, -dv, dv);
  };
  return TrackSpeeds{ramp(current.left, target.left), ramp(current.right, target.right)};
}

MiniRex::MiniRex(const Pose2& pose, const MiniRexOptions& options)
    : options_(options), pose_(pose) {
  CARTO_CHECK(options.body_side > 0.0 && options.track_separation > 0.0);
  CARTO_CHECK(options.max_track_speed > 0.0 && options.max_track_acceleration > 0.0);
}

void MiniRex::SetTarget(const TrackSpeeds& target) {
  const double vmax = options_.max_track_speed;
  target_ =
      TrackSpeeds{std::clamp(target.left, -vmax, vmax), std::clamp(target.right, -vmax, vmax)};
}

bool MiniRex::Step(Duration dt, double max_check_step, const CollisionCheck& collides,
                   std::mt19937_64& rng) {
  CARTO_CHECK(max_check_step > 0.0);
  const double seconds = ToSeconds(dt);
  const TrackSpeeds previous = speeds_;
  speeds_ = RampTrackSpeeds(speeds_, target_, seconds, options_);

  // Slip: a first-order Gauss-Markov process per track, stationary std dev
  // slip_sigma, drawn every step whether or not the robot moves (so the random
  // stream does not depend on the motion).
  std::normal_distribution<double> unit(0.0, 1.0);
  const double a = std::exp(-seconds / options_.slip_correlation_time);
  const double b = options_.slip_sigma * std::sqrt(1.0 - a * a);
  slip_left_ = a * slip_left_ + b * unit(rng);
  slip_right_ = a * slip_right_ + b * unit(rng);

  // The speed ramps linearly within the step: its mean is exact for the motion.
  const TrackSpeeds mean{0.5 * (previous.left + speeds_.left),
                         0.5 * (previous.right + speeds_.right)};
  const TrackSpeeds ground{mean.left * (1.0 + slip_left_), mean.right * (1.0 + slip_right_)};
  const BodyTwist twist = TrackKinematics(ground, options_);
  // Largest displacement of any footprint point: translation plus the corner's arc.
  const double sweep = std::abs(twist.linear) * seconds +
                       std::abs(twist.angular) * seconds * CircumscribedRadius(options_.body_side);
  const int substeps = std::max(1, static_cast<int>(std::ceil(sweep / max_check_step)));

  bool blocked = false;
  Pose2 next = pose_;
  if (sweep > 0.0) {
    for (int k = 1; k <= substeps && !blocked; ++k) {
      next = IntegrateTwist(pose_, twist, seconds * k / substeps);
      blocked = collides(next);
    }
  }

  if (blocked) {
    speeds_ = TrackSpeeds{};
    bumper_ = true;
    free_for_ = Duration::zero();
  } else {
    left_travel_ += mean.left * seconds;
    right_travel_ += mean.right * seconds;
    distance_ += (next.translation() - pose_.translation()).norm();
    pose_ = next;
    if (sweep > 0.0) free_for_ += dt;
    if (bumper_ && free_for_ >= options_.bumper_release_time) bumper_ = false;
  }
  acceleration_ = TrackSpeeds{(speeds_.left - previous.left) / seconds,
                              (speeds_.right - previous.right) / seconds};
  return blocked;
}

}  // namespace cartomatic::sim
