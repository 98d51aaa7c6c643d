#include "robot/sim/wander.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace cartomatic::sim {
namespace {

// What the scan says about the surroundings, in the robot frame.
struct Surroundings {
  double ahead = std::numeric_limits<double>::infinity();  // Free length of the lane ahead.
  double repulsion = 0.0;  // > 0: obstacles mostly on the left, turn right.
  double open_left = 0.0;  // Mean range on each side (m).
  double open_right = 0.0;
  double gap_angle = 0.0;  // Direction of the most open way the robot fits through (rad).
};

Surroundings Perceive(const LaserScan& scan, const WanderOptions& o, double bias) {
  Surroundings s;
  const double lane = o.body_half_width + o.side_margin;
  int n_left = 0, n_right = 0;
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    const double a = scan.BeamAngle(k);
    const bool valid = scan.IsReturn(k);
    const double r = valid ? scan.ranges[k] : scan.range_max;
    if (valid && scan.ranges[k] < scan.range_min) continue;
    const double x = r * std::cos(a);
    const double y = r * std::sin(a);
    if (valid && x > 0.0 && std::abs(y) < lane) {
      s.ahead = std::min(s.ahead, x - o.body_half_width);
    }
    if (valid && r < o.avoid_range && std::abs(a) < 0.6 * std::numbers::pi) {
      const double push = 1.0 / std::max(r, 0.05) - 1.0 / o.avoid_range;
      s.repulsion += (a > 0 ? 1.0 : -1.0) * push * std::cos(0.8 * a);
    }
    const double clipped = std::min(r, 4.0);
    if (a > 0.3 && a < 2.0) {
      s.open_left += clipped;
      ++n_left;
    } else if (a < -0.3 && a > -2.0) {
      s.open_right += clipped;
      ++n_right;
    }
  }
  if (n_left) s.open_left /= n_left;
  if (n_right) s.open_right /= n_right;

  // Gap following: the beam direction whose neighbourhood (about a body width
  // at 2 m) is the most open, preferring directions near `bias`.
  const int n = static_cast<int>(scan.ranges.size());
  const int window = std::max(1, static_cast<int>(std::lround(0.09 / scan.angle_increment)));
  double best = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    const double a = scan.BeamAngle(static_cast<size_t>(k));
    if (std::abs(a) > 0.55 * std::numbers::pi) continue;
    double open = o.gap_range;
    for (int m = std::max(0, k - window); m <= std::min(n - 1, k + window); ++m) {
      const float r = scan.ranges[static_cast<size_t>(m)];
      if (r >= scan.range_min) open = std::min(open, static_cast<double>(r));
    }
    const double score = open - o.gap_turn_penalty * std::abs(a - bias);
    if (score > best) {
      best = score;
      s.gap_angle = a;
    }
  }
  return s;
}

}  // namespace

WanderController::WanderController(const WanderOptions& options)
    : options_(options), rng_(options.seed) {}

TrackSpeeds WanderController::ToTracks(double linear, double angular) const {
  double left = linear - 0.5 * angular * options_.track_separation;
  double right = linear + 0.5 * angular * options_.track_separation;
  const double peak = std::max(std::abs(left), std::abs(right));
  if (peak > options_.max_track_speed) {
    left *= options_.max_track_speed / peak;
    right *= options_.max_track_speed / peak;
  }
  return TrackSpeeds{left, right};
}

void WanderController::StartTurn(Time now, double direction, bool random_length) {
  mode_ = Mode::kTurn;
  turn_direction_ = direction;
  Duration length = options_.min_turn_time;
  if (random_length) {
    std::uniform_real_distribution<double> u(ToSeconds(options_.min_turn_time),
                                             ToSeconds(options_.max_turn_time));
    length = FromSeconds(u(rng_));
  }
  mode_until_ = now + length;
}

TrackSpeeds WanderController::Update(const LaserScan& scan, bool bumper_pressed) {
  const Time now = scan.stamp;
  const double dt = has_update_ ? std::max(0.0, ToSeconds(now - last_update_)) : 0.0;
  last_update_ = now;
  has_update_ = true;
  if (now >= bias_until_) {
    std::uniform_real_distribution<double> bias(-options_.max_bias, options_.max_bias);
    std::uniform_real_distribution<double> hold(3.0, 10.0);
    bias_ = bias(rng_);
    bias_until_ = now + FromSeconds(hold(rng_));
  }
  const Surroundings s = Perceive(scan, options_, bias_);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double coin = unit(rng_);  // Drawn every update to keep the stream simple.
  const double open_side = s.open_left >= s.open_right ? 1.0 : -1.0;

  // A pressed bumper means the current motion is blocked: escape, trying the
  // next manoeuvre if it stays pressed (backing up may be blocked too).
  const bool fresh_bump =
      bumper_pressed && (!reacted_to_bump_ || now - last_bump_reaction_ > FromSeconds(0.4));
  if (fresh_bump) {
    reacted_to_bump_ = true;
    last_bump_reaction_ = now;
    if (mode_ == Mode::kBackUp) {
      StartTurn(now, coin < 0.5 ? 1.0 : -1.0, true);
    } else if (mode_ == Mode::kTurn) {
      mode_ = Mode::kBackUp;
      mode_until_ = now + options_.backup_time;
      turn_direction_ = -turn_direction_;
    } else {
      mode_ = Mode::kBackUp;
      mode_until_ = now + options_.backup_time;
      turn_direction_ = coin < 0.7 ? open_side : -open_side;
    }
  } else if (!bumper_pressed) {
    reacted_to_bump_ = false;
  }

  switch (mode_) {
    case Mode::kBackUp:
      if (now >= mode_until_) {
        StartTurn(now, turn_direction_, true);
        break;
      }
      return ToTracks(-options_.backup_speed, 0.0);
    case Mode::kTurn:
      if (now >= mode_until_ && s.ahead > 1.5 * options_.stop_distance) {
        mode_ = Mode::kForward;
        break;
      }
      return ToTracks(0.0, turn_direction_ * options_.turn_rate);
    case Mode::kForward:
      break;
  }

  if (s.ahead < options_.stop_distance) {
    StartTurn(now, coin < 0.8 ? open_side : -open_side, false);
    return ToTracks(0.0, turn_direction_ * options_.turn_rate);
  }
  if (coin < options_.random_turn_rate * dt) {
    StartTurn(now, coin < 0.5 * options_.random_turn_rate * dt ? 1.0 : -1.0, true);
    return ToTracks(0.0, turn_direction_ * options_.turn_rate);
  }
  // Random yaw drift: a slowly varying rate, so paths curve instead of zig-zag.
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double keep = std::exp(-dt / 2.0);
  drift_ = keep * drift_ + options_.drift_sigma * std::sqrt(1.0 - keep * keep) * gauss(rng_);
  const double yaw =
      std::clamp(options_.gap_gain * s.gap_angle - options_.avoid_gain * s.repulsion + drift_,
                 -options_.max_yaw_rate, options_.max_yaw_rate);
  const double slow = std::clamp(
      (s.ahead - options_.stop_distance) / (options_.slow_distance - options_.stop_distance), 0.25,
      1.0);
  return ToTracks(options_.cruise_speed * slow, yaw);
}

}  // namespace cartomatic::sim
