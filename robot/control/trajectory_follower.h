// Trajectory following for the tracked MiniRex: pure pursuit (Coulter 1992)
// on the planner's time-stamped trajectory (paper §VI), turning the current
// pose into left/right track speeds, with a safety stop when the distance map
// or the front ultrasonic sensor shows an obstacle within the braking distance.
#ifndef CARTOMATIC_ROBOT_CONTROL_TRAJECTORY_FOLLOWER_H_
#define CARTOMATIC_ROBOT_CONTROL_TRAJECTORY_FOLLOWER_H_

#include <cstddef>
#include <optional>
#include <string_view>

#include "robot/planning/trajectory.h"
#include "shared/core/distance_map.h"
#include "shared/core/pose2.h"

namespace cartomatic::control {

struct TrajectoryFollowerOptions {
  // Drive: MiniRex, the same numbers as robot/sim's MiniRexOptions.
  double track_separation = 0.20;       // Centre-to-centre distance of the tracks (m).
  double skid_factor = 0.75;            // Actual / geometric yaw rate of skidding tracks.
  double max_track_speed = 0.5;         // Commands are clamped to ±this (m/s).
  double max_track_acceleration = 1.0;  // Commands change by at most this (m/s²).
  // Pure pursuit.
  double lookahead = 0.30;  // Distance to the look-ahead point (m).
  double min_speed = 0.05;  // Speed floor while following, where the plan rests (m/s).
  double turn_in_place_angle =
      0.6;                       // Turn in place when the look-ahead point is further off (rad).
  double turn_gain = 3.0;        // Yaw rate per radian of bearing when turning in place (1/s).
  double max_turn_rate = 2.0;    // Yaw rate limit when turning in place (rad/s).
  double goal_tolerance = 0.05;  // Arrived when the centre is this close to the end (m).
  // Safety stop.
  double stop_clearance =
      0.15;  // Body centre never predicted closer to an obstacle (m): 0.125 + margin.
  double stop_horizon = 0.3;   // Prediction beyond the braking time (s).
  double sonar_margin = 0.10;  // Front range below braking distance + this stops (m).
};

enum class FollowerState {
  kIdle,            // No trajectory.
  kFollowing,       // Driving along the trajectory.
  kTurningInPlace,  // The look-ahead point is too far off the heading.
  kArrived,         // Within goal_tolerance of the last sample; stays until a new trajectory.
  kStoppedByMap,    // Distance map: an obstacle within the predicted braking path.
  kStoppedBySonar,  // Front ultrasonic range below the braking distance.
};
std::string_view FollowerStateName(FollowerState state);

struct TrackCommand {
  double left = 0.0;   // m/s.
  double right = 0.0;  // m/s.
  FollowerState state = FollowerState::kIdle;
};

// Not thread-safe; owned by the control loop. Deterministic: its state is the
// trajectory, the progress along it and the last command, and Update is a
// function of them and its arguments.
class TrajectoryFollower {
 public:
  explicit TrajectoryFollower(const TrajectoryFollowerOptions& options = {});

  // Replaces the trajectory and restarts from its beginning.
  void SetTrajectory(planning::Trajectory trajectory);

  // One control period. pose: the robot's estimate (map frame). dt: seconds
  // since the previous call (> 0). distance_map: borrowed for the call, may be
  // null (no map check). front_range: the front sonar's range (m), if a
  // reading is fresh.
  TrackCommand Update(const Pose2& pose, double dt, const DistanceMap* distance_map,
                      std::optional<double> front_range);

  // Index of the trajectory sample nearest the robot (monotone).
  size_t progress() const { return progress_; }
  const TrajectoryFollowerOptions& options() const { return options_; }

 private:
  // Track speeds for a twist, scaled down together to the speed limit.
  TrackCommand ToTracks(double v, double w, FollowerState state) const;
  // Moves the command towards `target` within the acceleration limit.
  TrackCommand Ramp(const TrackCommand& target, double dt) const;
  bool MapBlocks(const Pose2& pose, double v, double w, const DistanceMap& map) const;

  TrajectoryFollowerOptions options_;
  planning::Trajectory trajectory_;
  size_t progress_ = 0;
  bool arrived_ = false;
  TrackCommand last_;
};

}  // namespace cartomatic::control

#endif  // CARTOMATIC_ROBOT_CONTROL_TRAJECTORY_FOLLOWER_H_
