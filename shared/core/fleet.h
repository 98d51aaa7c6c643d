// The fleet's vocabulary: what robots, the ground station and the mission
// supervisor say to and about each other, in core types. One type per concept
// (one robot mode, one mission command, one keyframe, one mission end); the
// DDS messages (shared/msgs) convert to these in one place (shared/dds), and
// names as strings exist only at the presentation edge (JSON, logs).
#ifndef CARTOMATIC_SHARED_CORE_FLEET_H_
#define CARTOMATIC_SHARED_CORE_FLEET_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"
#include "shared/core/time.h"

namespace cartomatic {

// A robot's mission mode (paper §VII: explore, then return to the start area).
//
//   idle --start--> exploring --(nothing left | time nearly up | battery low)--> returning
//   returning --(at the start)--> done
//   any --abort--> aborted     exploring/returning --(keeps failing)--> stuck
//   failed: the robot's own software reports it cannot go on (e.g. lost localisation).
//
// Values are the wire values of RobotState.mode (ROBOT_MODE_* in
// shared/msgs/cartomatic.idl, docs/protocol.md): append only.
enum class RobotMode : uint8_t {
  kIdle = 0,       // Waiting for a start command; tracks stopped.
  kExploring = 1,  // Driving to frontiers chosen by the allocator.
  kReturning = 2,  // Driving back to its start pose.
  kDone = 3,       // Back at the start (or nothing to do); tracks stopped.
  kAborted = 4,    // Stopped by an operator command; tracks stopped.
  kStuck = 5,      // Could not make progress after repeated replanning; tracks stopped.
  kFailed = 6,     // Cannot go on (a fault of its own); tracks stopped.
};
inline constexpr uint8_t kRobotModeCount = 7;

// The robot no longer moves on its own: done, aborted, stuck or failed.
constexpr bool IsFinal(RobotMode mode) {
  return mode == RobotMode::kDone || mode == RobotMode::kAborted || mode == RobotMode::kStuck ||
         mode == RobotMode::kFailed;
}
// "idle", "exploring", ... (docs/api.md, docs/protocol.md); "invalid" otherwise.
std::string_view RobotModeName(RobotMode mode);
std::optional<RobotMode> RobotModeFromName(std::string_view name);
std::optional<RobotMode> RobotModeFromWire(uint8_t value);

// How well a robot knows where it is (RobotState.localisation, LOCALISATION_*
// in shared/msgs/cartomatic.idl): append only. The robot's own estimate
// (robot/node/localisation_monitor.h, docs/node.md "Knowing when it is lost").
enum class LocalisationState : uint8_t {
  kOk = 0,        // Scans match the map and agree with the wheels.
  kDegraded = 1,  // Weakly constrained or a few bad scans: mapping paused, still trusted.
  kLost = 2,      // Lost track: no insertions, the robot stops and relocalises.
};
inline constexpr uint8_t kLocalisationStateCount = 3;
// "ok", "degraded", "lost"; "invalid" otherwise.
std::string_view LocalisationStateName(LocalisationState state);
std::optional<LocalisationState> LocalisationStateFromName(std::string_view name);
std::optional<LocalisationState> LocalisationStateFromWire(uint8_t value);

// The RGB-D sensor's calibration against the LIDAR at the mission's start
// (RobotState.calibration, CALIBRATION_* in shared/msgs/cartomatic.idl):
// append only. robot/node/calibration_phase.h, docs/perception.md (issue 14).
enum class CalibrationState : uint8_t {
  kNone = 0,     // Not calibrated: RGB-D off, or not started.
  kRunning = 1,  // Turning in place, collecting views.
  kOk = 2,       // Calibrated: the robot uses the estimated extrinsic.
  kRefused = 3,  // The views could not determine the mount: the nominal one is kept.
};
inline constexpr uint8_t kCalibrationStateCount = 4;
// "none", "running", "ok", "refused"; "invalid" otherwise.
std::string_view CalibrationStateName(CalibrationState state);
std::optional<CalibrationState> CalibrationStateFromWire(uint8_t value);

// MissionCommand.robot of a command for every robot (the wire's ALL_ROBOTS).
inline constexpr int kAllRobots = -1;

// Values are the wire values of MissionCommand.command (MISSION_*): append only.
enum class MissionCommandKind : uint8_t {
  kStart = 0,       // Start exploring (robots taking part).
  kAbort = 1,       // Stop every robot now.
  kStopRobot = 2,   // Stop one robot now (an abort addressed to one robot).
  kReturnHome = 3,  // Stop exploring and drive back to the start.
  // Issue 17 §6: before a start, put the robots' start area at `place` (the
  // process that runs the fleet, `cartomatic mission`, restarts the simulator
  // and the nodes there). Not for the robots: they ignore it.
  kPlace = 4,
};
inline constexpr uint8_t kMissionCommandKindCount = 5;
std::string_view MissionCommandKindName(MissionCommandKind kind);
std::optional<MissionCommandKind> MissionCommandKindFromWire(uint8_t value);

// Issue 17 §6: where an operator wants the robots' start area (the centre of
// World::StartArea's layout), numbered by the station that asked.
struct StartPlacement {
  uint32_t id = 0;                  // The station's request number (> 0).
  Eigen::Vector2d point{0.0, 0.0};  // Mission frame (m).
  std::optional<double> heading;    // The robots' heading (rad); none = the layout's own.
};

// An operator's (or supervisor's) command to the fleet.
struct MissionCommand {
  uint32_t mission_id = 0;
  MissionCommandKind kind = MissionCommandKind::kStart;
  int robot = kAllRobots;               // kAllRobots or one robot.
  std::optional<Duration> time_limit;   // kStart: mission length (none = the robot's default).
  std::optional<std::string> strategy;  // kStart: exploration strategy (none = default).
  Time stamp{};                         // When it was issued (mission clock).
  std::optional<StartPlacement> place;  // kPlace (mission_id 0): where the start area goes.

  // True when the command addresses `robot_id`.
  bool Addresses(int robot_id) const { return robot == kAllRobots || robot == robot_id; }
  static MissionCommand Of(MissionCommandKind kind, int robot = kAllRobots) {
    MissionCommand c;
    c.kind = kind;
    c.robot = robot;
    return c;
  }
};

// A scan with the pose it was inserted at (the robot's SLAM keyframe): what the
// ground station builds the mission's map from (paper §V).
struct Keyframe {
  uint32_t seq = 0;       // Increases by one per keyframe of a robot.
  Time stamp{};           // Of the scan.
  Pose2 pose;             // The robot's pose, mission frame.
  Pose2 sensor_in_robot;  // LIDAR mount in the robot frame.
  LaserScan scan;         // In the sensor frame.
};

// A robot's report of itself (RobotState on the wire, 5 Hz).
struct RobotStatus {
  int robot = 0;
  Time stamp{};
  Pose2 pose;  // Estimated, mission frame.
  // From the tracks when their odometry is current (signed: backing off is
  // negative), else smoothed from the pose estimates.
  double linear_velocity = 0.0;   // m/s.
  double angular_velocity = 0.0;  // rad/s.
  double state_of_charge = 1.0;   // 0..1.
  RobotMode mode = RobotMode::kIdle;
  std::optional<Eigen::Vector2d> target;  // Current exploration goal.
  std::vector<Eigen::Vector2d> path;      // Planned path (the wire keeps at most 64 points).
  double distance = 0.0;                  // Travelled since the start, from the estimates (m).
  int frontiers = 0;                      // Frontiers seen at the last allocation.
  uint32_t dropped_samples = 0;           // Malformed DDS samples this robot has dropped.
  std::string detail;                     // Why the last transition happened.
  uint32_t keyframes_recorded = 0;        // Keyframes recorded since the node started.
  LocalisationState localisation = LocalisationState::kOk;
  double localisation_quality = 1.0;  // 0 (no agreement with the map) .. 1.
  // Issue 14 §3: the Kinect's calibration and the RMS of its walls' offset
  // equations (m; 0 unless kOk).
  CalibrationState calibration = CalibrationState::kNone;
  double calibration_residual = 0.0;
};

// Why a mission ended.
enum class MissionEnd : uint8_t {
  kAllFinished,  // Every robot taking part is final or lost.
  kTimeLimit,    // The time limit passed.
  kAborted,      // The operator aborted it.
  kInterrupted,  // The supervisor was stopped (signal) before the mission ended.
  // The ground station found it unfinished when it started again and could not
  // resume it (only the newest running mission is resumed).
  kServerRestart,
};
// "all_finished", "time_limit", "aborted", "interrupted", "server_restart"
// (summary.json, docs/api.md).
std::string_view MissionEndName(MissionEnd end);
std::optional<MissionEnd> MissionEndFromName(std::string_view name);

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_FLEET_H_
