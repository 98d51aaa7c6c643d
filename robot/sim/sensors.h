// Sensor models of the MiniRex (paper §VII.A): Hokuyo UTM-30LX LIDAR, track
// encoders, battery, ultrasonic proximity sensors and bumper. Each is a
// function or a small class of its inputs (world, true poses, a random
// generator); the Simulator decides when they run. Numbers: docs/simulator.md.
#ifndef CARTOMATIC_ROBOT_SIM_SENSORS_H_
#define CARTOMATIC_ROBOT_SIM_SENSORS_H_

#include <chrono>
#include <cstdint>
#include <numbers>
#include <random>
#include <span>
#include <vector>

#include "robot/sim/minirex.h"
#include "robot/sim/world.h"
#include "robot/sim/world3d.h"
#include "shared/core/pose2.h"
#include "shared/core/remission.h"
#include "shared/core/sensor_data.h"
#include "shared/core/time.h"

namespace cartomatic::sim {

// ---------------------------------------------------------------------------
// Hokuyo UTM-30LX.
struct LidarOptions {
  double angle_min = -0.75 * std::numbers::pi;               // First beam: -135° (to the right).
  double angle_increment = 0.25 * std::numbers::pi / 180.0;  // 0.25° steps.
  int num_beams = 1081;                                      // 270° inclusive of both ends.
  double range_min = 0.1;                                    // Datasheet minimum (m).
  double range_max = 30.0;         // Datasheet maximum (m); no return = this.
  double near_sigma = 0.010;       // Noise std dev below near_limit (m): ±30 mm / 3.
  double far_sigma = 0.050 / 3.0;  // Noise std dev beyond near_limit (m): ±50 mm / 3.
  double near_limit = 10.0;        // Where the accuracy class changes (m).
  Pose2 mount;                     // Sensor in the robot frame (centre).
  double height = 0.40;            // Scan plane above the floor (m): objects reaching it are seen.
  // A beam meeting a glass pane goes through it with this probability (one
  // uniform draw per glass hit; no draw where there is no glass).
  double glass_pass_probability = 0.3;
  Duration period = std::chrono::milliseconds(25);  // 40 Hz.
  // Remission intensities (issue 15 §1, docs/simulator.md "Remission"): each
  // return gets remission.Intensity(surface remission, true range, incidence
  // cosine) times (1 + intensity_sigma_rel * N) plus intensity_sigma_abs * N,
  // at least 0. Surfaces: the wall face's material (glass's own weak
  // remission where the beam reflects off a pane), the object's remission,
  // body_remission for other robots, default_remission without a 3D world.
  bool intensities = true;
  RemissionModel remission;
  double intensity_sigma_rel = 0.05;  // Speckle / receiver noise, relative.
  double intensity_sigma_abs = 2.0;   // Additive noise (intensity units).
  double default_remission = 0.7;     // Walls without a 3D world (white paint).
  double body_remission = 0.5;        // Other robots' bodies.
};

// One scan from `sensor_pose` (world frame) against the walls and the other
// robots' square bodies (side body_side). Beams with no return within range_max
// read exactly range_max; returns closer than range_min read 0 (invalid, as the
// UTM-30LX reports an error code there). Draws num_beams normals from rng.
// With a 3D world (borrowed, may be nullptr; built on `world`): objects whose
// height range contains options.height are seen by their cross-section, and a
// beam meeting a glass pane passes it with options.glass_pass_probability
// (then it ends at the next opaque wall). With options.intensities, one
// intensity per beam from a generator of its own seeded by the stamp and the
// pose, so that the range stream of `rng` is what it is without them.
LaserScan SimulateLaserScan(const World& world, const Pose2& sensor_pose,
                            std::span<const Pose2> other_bodies, double body_side,
                            const LidarOptions& options, std::mt19937_64& rng, Time stamp,
                            const World3D* world3d = nullptr);

// ---------------------------------------------------------------------------
// Track encoders: a Faulhaber IE2-512 on each motor shaft.
struct EncoderOptions {
  double counts_per_motor_turn = 2048.0;            // IE2-512: 512 lines, x4 quadrature.
  double gear_ratio = 19.0;                         // Faulhaber 26/1 planetary gearhead 19:1.
  double sprocket_radius = 0.025;                   // Track drive sprocket pitch radius (m).
  Duration period = std::chrono::milliseconds(20);  // 50 Hz, the ATmega2560 odometry loop.

  double ticks_per_metre() const {
    return counts_per_motor_turn * gear_ratio / (2.0 * std::numbers::pi * sprocket_radius);
  }
};

// Turns cumulative track travel (what the sprockets turned, slip included as
// the difference from the ground truth) into cumulative ticks and speeds
// measured over the last period. Not thread-safe.
class TrackEncoders {
 public:
  explicit TrackEncoders(const EncoderOptions& options) : options_(options) {}

  // REQUIRES: stamp increases between calls.
  TrackOdometry Read(double left_travel, double right_travel, Time stamp);

 private:
  EncoderOptions options_;
  bool has_previous_ = false;
  TrackOdometry previous_;
};

// ---------------------------------------------------------------------------
// Battery: the two 22.2 V 3300 mAh Li-Po packs in parallel (6S2P).
struct BatteryOptions {
  int series_cells = 6;          // 22.2 V nominal = 6 x 3.7 V.
  double capacity_ah = 6.6;      // Two 3.3 Ah packs in parallel.
  double usable_fraction = 0.9;  // Of the rating, above 3.3 V/cell, for packs some cycles old.
  double internal_resistance = 0.035;    // Pack (ohm): 6 x ~12 mOhm per cell, two in parallel.
  double initial_state_of_charge = 1.0;  // Fully charged at the start of a mission.
  double electronics_power = 48.0;       // W: PC + LIDAR + Kinect + MCU/sonars/Wi-Fi, via DC-DC.
  double robot_mass = 5.0;               // kg, for the traction power.
  double rolling_resistance = 0.15;      // Tracked vehicle on indoor floor.
  double turning_resistance = 0.5;       // Lateral friction coefficient when skid-steering.
  double track_contact_length = 0.22;    // Length of track on the ground (m).
  double drivetrain_efficiency = 0.55;   // Motor (~80%) x gearhead (~70%).
  double voltage_noise = 0.02;           // Voltage sensor std dev (V).
  Duration period = std::chrono::seconds(1);  // 1 Hz.
};

// Electrical power (W) drawn by the two drive motors for the given track
// speeds (m/s) and accelerations (m/s²); brushed-motor PWM drives do not
// regenerate, so braking costs nothing and gives nothing back.
double MotorPower(const TrackSpeeds& speeds, const TrackSpeeds& acceleration,
                  const MiniRexOptions& body, const BatteryOptions& options);

// Open-circuit voltage of one Li-Po cell at a state of charge (0..1):
// 4.20 V full, ~3.7 V over the flat middle, 3.30 V empty.
double LiPoCellVoltage(double state_of_charge);

// Coulomb counting plus an open-circuit-voltage curve and an internal
// resistance. Not thread-safe.
class Battery {
 public:
  explicit Battery(const BatteryOptions& options);

  // Draws electronics_power + motor_power for dt. The packs are empty (state of
  // charge 0, 19.8 V open circuit) before the voltage under load collapses.
  void Discharge(double motor_power, Duration dt);

  bool empty() const { return state_of_charge_ <= 0.0; }
  double state_of_charge() const { return state_of_charge_; }
  // Terminal voltage under the present load (no noise).
  double voltage() const;
  double current() const { return current_; }
  // A measurement: voltage with sensor noise from rng.
  BatteryState Read(Time stamp, std::mt19937_64& rng) const;

 private:
  BatteryOptions options_;
  double state_of_charge_;
  double current_ = 0.0;
};

// ---------------------------------------------------------------------------
// Ultrasonic proximity sensors (Devantech SRF05 class): a ring of sonars at
// the body edge, each cone approximated by a fan of rays.
struct SonarOptions {
  std::vector<Pose2> mounts = {  // In the robot frame: front, left, rear, right.
      Pose2(0.125, 0.0, 0.0), Pose2(0.0, 0.125, 0.5 * std::numbers::pi),
      Pose2(-0.125, 0.0, std::numbers::pi), Pose2(0.0, -0.125, -0.5 * std::numbers::pi)};
  double cone_angle = 30.0 * std::numbers::pi / 180.0;  // Full beam width (rad).
  int rays_per_cone = 5;                                // Rays spread evenly over the cone.
  double range_min = 0.03;                              // Closer echoes read range_min (m).
  double range_max = 3.0;                               // No echo reads range_max (m).
  double sigma = 0.01;                                  // Range noise std dev (m).
  Duration period = std::chrono::milliseconds(100);     // 10 Hz, all sonars fired in turn.
};

struct SonarReading {
  Time stamp;
  double range_min = 0.0;
  double range_max = 0.0;
  std::vector<float> ranges;  // One per SonarOptions::mounts entry (m).
};

// The nearest echo of each sonar against walls and other robots.
SonarReading SimulateSonar(const World& world, const Pose2& robot_pose,
                           std::span<const Pose2> other_bodies, double body_side,
                           const SonarOptions& options, std::mt19937_64& rng, Time stamp);

// ---------------------------------------------------------------------------
// Bumper: a contact switch, reported when it changes.
struct BumperEvent {
  Time stamp;
  bool pressed = false;
};

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_SENSORS_H_
