// Dead reckoning from the MiniRex's track encoders (TrackOdometry, 50 Hz), for
// the scan matcher's initial guess on the robot.
//
// Slam-O-matic is odometry-free (paper §II) and so is `cartomatic slam` by
// default. On the robot the constant-velocity prediction has one failure the
// offline logs do not show: in a corridor whose ends are hidden (behind the
// robot, or by a peer whose returns are dropped) translation along the axis is
// unconstrained, a small slip becomes a velocity, and the prediction feeds it
// back until the estimate runs away at tens of m/s. The tracks' increments
// bound that: the matcher starts from where the wheels say the robot went.
//
// Not thread-safe.
#ifndef CARTOMATIC_ROBOT_NODE_WHEEL_ODOMETRY_H_
#define CARTOMATIC_ROBOT_NODE_WHEEL_ODOMETRY_H_

#include <Eigen/Core>
#include <deque>
#include <optional>

#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct WheelOdometryOptions {
  double track_separation = 0.20;  // Centre-to-centre distance of the tracks (m).
  double history = 1.0;            // Poses kept for interpolation (s).
  double max_extrapolation = 0.1;  // A query this far past the last reading still answers (s).
};

class WheelOdometry {
 public:
  explicit WheelOdometry(const WheelOdometryOptions& options = {}) : options_(options) {}

  // Integrates the reading's speeds over the time since the previous one. A
  // reading older than the previous (a clock restart) starts the integration
  // again from the current pose, so the odometry frame stays continuous.
  void Add(const TrackOdometry& reading);

  // The odometry pose at `stamp`: interpolated between readings, or
  // extrapolated at the last speeds up to max_extrapolation past the last one;
  // nullopt when there is no reading near enough.
  std::optional<Pose2> At(Time stamp) const;

  // Speeds of the last reading (m/s forward, rad/s counter-clockwise) if it is
  // at most max_extrapolation older than `now`.
  std::optional<Eigen::Vector2d> Speeds(Time now) const;

 private:
  struct Sample {
    Time stamp;
    Pose2 pose;
    double v = 0.0, w = 0.0;  // Speeds of the reading (m/s, rad/s).
  };
  WheelOdometryOptions options_;
  std::deque<Sample> samples_;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_WHEEL_ODOMETRY_H_
