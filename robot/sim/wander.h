// A scripted wander behaviour for demos and soak tests: drive forward, steer
// away from what is near, turn in place towards the more open side when the way
// ahead is blocked, back up and turn when the bumper is pressed. Uses only what
// a robot senses (its LaserScan and bumper), with seeded randomness so that
// robots spread out, and outputs track speeds. Not an explorer: MinPos
// (robot/exploration) is.
#ifndef CARTOMATIC_ROBOT_SIM_WANDER_H_
#define CARTOMATIC_ROBOT_SIM_WANDER_H_

#include <chrono>
#include <cstdint>
#include <random>

#include "robot/sim/minirex.h"
#include "shared/core/sensor_data.h"
#include "shared/core/time.h"

namespace cartomatic::sim {

struct WanderOptions {
  uint64_t seed = 1;               // Random turns; give each robot its own.
  double cruise_speed = 0.35;      // Forward speed in the open (m/s).
  double max_track_speed = 0.5;    // Track speed limit of the robot (m/s).
  double track_separation = 0.20;  // Of the robot (m).
  double body_half_width = 0.125;  // Half the footprint side (m).
  double side_margin = 0.10;       // Lane checked ahead: half width plus this (m).
  double stop_distance = 0.35;     // Turn in place when the lane is blocked this close (m).
  double slow_distance = 1.2;      // Slow down from here to stop_distance (m).
  double avoid_range = 0.8;        // Obstacles nearer than this push the heading away (m).
  double avoid_gain = 0.25;        // Yaw rate (rad/s) per unit of repulsion.
  double max_yaw_rate = 1.5;       // While driving (rad/s).
  double turn_rate = 1.8;          // Turning in place (rad/s).
  double backup_speed = 0.15;      // Backing up after a bump (m/s).
  Duration backup_time = std::chrono::milliseconds(700);     // How long to back up.
  Duration min_turn_time = std::chrono::milliseconds(400);   // Shortest turn in place.
  Duration max_turn_time = std::chrono::milliseconds(1600);  // Longest random turn in place.
  double random_turn_rate = 0.04;  // Spontaneous turns per second, for coverage.
  double drift_sigma = 0.1;        // Random yaw-rate wander while driving (rad/s).
  double gap_range = 5.0;          // Openness counted up to this range (m).
  double gap_turn_penalty = 1.0;   // Metres of openness a radian of turning must win.
  double gap_gain = 1.2;           // Yaw rate (rad/s) per radian towards the open gap.
  double max_bias = 1.0;           // Random preferred direction, re-drawn every 3-10 s (rad).
};

// Not thread-safe; one per robot.
class WanderController {
 public:
  explicit WanderController(const WanderOptions& options = {});

  // One control step per scan (the scan's stamp is the controller's clock).
  // REQUIRES: the LIDAR is at the robot centre, x forward.
  TrackSpeeds Update(const LaserScan& scan, bool bumper_pressed);

  enum class Mode { kForward, kBackUp, kTurn };
  Mode mode() const { return mode_; }

 private:
  void StartTurn(Time now, double direction, bool random_length);
  TrackSpeeds ToTracks(double linear, double angular) const;

  WanderOptions options_;
  std::mt19937_64 rng_;
  Mode mode_ = Mode::kForward;
  Time mode_until_;
  double turn_direction_ = 1.0;
  double drift_ = 0.0;
  double bias_ = 0.0;
  Time bias_until_;
  Time last_update_;
  bool has_update_ = false;
  Time last_bump_reaction_;
  bool reacted_to_bump_ = false;
};

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_WANDER_H_
