// The MiniRex body (paper §VII.A): a 0.25 x 0.25 m square tracked robot driven
// by two Faulhaber 2657 012 CR DC gear motors. Models the motor speed loop
// (speed and acceleration limits), the track/ground interaction (slip and skid)
// and contact: a body whose next position would overlap a wall or another robot
// does not move and presses its bumper. Numbers: docs/simulator.md.
#ifndef CARTOMATIC_ROBOT_SIM_MINIREX_H_
#define CARTOMATIC_ROBOT_SIM_MINIREX_H_

#include <functional>
#include <random>

#include "shared/core/pose2.h"
#include "shared/core/time.h"

namespace cartomatic::sim {

struct MiniRexOptions {
  double body_side = 0.25;              // Square footprint side (m), paper §VII.A.
  double track_separation = 0.20;       // Centre-to-centre distance of the tracks (m).
  double max_track_speed = 0.5;         // Speed loop limit per track (m/s), ~60% of no-load.
  double max_track_acceleration = 1.0;  // Speed loop ramp per track (m/s²), also the watchdog stop.
  double skid_factor = 0.75;            // Actual / geometric yaw rate when the tracks skid.
  double slip_sigma = 0.03;             // Std dev of each track's relative ground-speed error.
  double slip_correlation_time = 0.5;   // Slip varies slowly: Gauss-Markov time constant (s).
  Duration bumper_release_time = std::chrono::milliseconds(100);  // Contact switch debounce.
};

// Speeds of the two tracks (m/s, positive forward).
struct TrackSpeeds {
  double left = 0.0;
  double right = 0.0;
  bool operator==(const TrackSpeeds&) const = default;
};

// Forward speed (m/s) and yaw rate (rad/s) of the body.
struct BodyTwist {
  double linear = 0.0;
  double angular = 0.0;
};

// Tracked differential drive with skid: v = (l + r) / 2, w = skid (r - l) / B.
BodyTwist TrackKinematics(const TrackSpeeds& ground, const MiniRexOptions& options);

// Exact integration of a constant twist over dt seconds (an arc).
Pose2 IntegrateTwist(const Pose2& pose, const BodyTwist& twist, double dt);

// Moves `current` towards `target` by at most max_track_acceleration * dt per
// track, after clamping the target to ±max_track_speed.
TrackSpeeds RampTrackSpeeds(const TrackSpeeds& current, const TrackSpeeds& target, double dt,
                            const MiniRexOptions& options);

// Returns true when the body at this pose would overlap something.
using CollisionCheck = std::function<bool(const Pose2&)>;

// One robot body. Not thread-safe; owned by the Simulator.
class MiniRex {
 public:
  MiniRex(const Pose2& pose, const MiniRexOptions& options);

  // The speed loop's set point (clamped to the speed limit).
  void SetTarget(const TrackSpeeds& target);

  // Advances the body by dt. The motion is checked in sub-steps that move no
  // point of the footprint by more than `max_check_step` metres (half a wall
  // cell makes one-pixel walls impassable); if any sub-step collides, the body
  // does not move at all this step, its tracks stop and the bumper is pressed.
  // Draws the slip noise from `rng`. Returns true when blocked.
  bool Step(Duration dt, double max_check_step, const CollisionCheck& collides,
            std::mt19937_64& rng);

  const Pose2& pose() const { return pose_; }
  // The body is lifted and set down at `pose` (the kidnap fault): the tracks'
  // state is kept, the encoders see nothing of it.
  void Teleport(const Pose2& pose) { pose_ = pose; }
  // What the motors turn (encoders measure this, not the ground speed).
  const TrackSpeeds& track_speeds() const { return speeds_; }
  const TrackSpeeds& target() const { return target_; }
  // Track acceleration over the last step (m/s²), for the battery model.
  const TrackSpeeds& track_acceleration() const { return acceleration_; }
  // Cumulative track travel at the sprockets (m), what the encoders count.
  double left_track_travel() const { return left_travel_; }
  double right_track_travel() const { return right_travel_; }
  // Ground-truth path length of the body centre (m).
  double distance_travelled() const { return distance_; }
  bool bumper_pressed() const { return bumper_; }
  const MiniRexOptions& options() const { return options_; }

 private:
  MiniRexOptions options_;
  Pose2 pose_;
  TrackSpeeds target_;
  TrackSpeeds speeds_;
  TrackSpeeds acceleration_;
  double slip_left_ = 0.0;
  double slip_right_ = 0.0;
  double left_travel_ = 0.0;
  double right_travel_ = 0.0;
  double distance_ = 0.0;
  bool bumper_ = false;
  Duration free_for_ = Duration::zero();  // Time since the last blocked step.
};

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_MINIREX_H_
