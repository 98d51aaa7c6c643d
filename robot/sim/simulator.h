// The MiniRex world simulator: a World, N MiniRex bodies and their sensors,
// advanced in simulated time (design.md, process `cartomatic-sim`).
//
// Step mode: Step(dt) integrates the physics in fixed sub-steps
// (options.physics_step) and produces every sensor reading that falls due in
// the interval, each at its own rate (LIDAR 40 Hz, odometry 50 Hz, sonar 10 Hz,
// battery 1 Hz; bumper on change). Readings wait in a bounded per-robot outbox
// until the caller drains it with TakeEvents.
//
// Deterministic: no clock, no I/O, no threads. Every random draw comes from a
// per-robot std::mt19937_64 seeded from (options.seed, robot id), and draws are
// made in a fixed order, so the same seed, robots and command sequence give
// bit-identical runs. How fast simulated time runs against the wall clock is
// the runner's business (real_time_pacer.h).
#ifndef CARTOMATIC_ROBOT_SIM_SIMULATOR_H_
#define CARTOMATIC_ROBOT_SIM_SIMULATOR_H_

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <variant>
#include <vector>

#include "robot/sim/minirex.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/sensors.h"
#include "robot/sim/world.h"
#include "robot/sim/world3d.h"
#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::sim {

struct SimulatorOptions {
  uint64_t seed = 1;                                           // Root of every random stream.
  Duration physics_step = std::chrono::milliseconds(5);        // Fixed integration step.
  Duration command_deadline = std::chrono::milliseconds(250);  // Watchdog: stop without commands.
  size_t outbox_capacity = 4096;                               // Per robot; oldest dropped beyond.
  MiniRexOptions body;
  LidarOptions lidar;
  EncoderOptions encoders;
  BatteryOptions battery;
  SonarOptions sonar;
  // The simulated Kinect (rgbd_camera.h): off by default. When on, every robot
  // renders one RgbdFrame per kinect_period from its true pose and its true
  // camera mount (needs an attached World3D).
  bool kinect_enabled = false;
  KinectOptions kinect;
  Duration kinect_period = std::chrono::milliseconds(500);
};

using SensorReading =
    std::variant<LaserScan, TrackOdometry, BatteryState, SonarReading, BumperEvent, RgbdFrame>;

// One reading of one robot's sensors.
struct SensorEvent {
  int robot = 0;
  SensorReading reading;

  Time stamp() const {
    return std::visit([](const auto& r) { return r.stamp; }, reading);
  }
};

// Not thread-safe: owned by one thread (the simulator loop), which also drains
// the events and forwards the commands.
class Simulator {
 public:
  explicit Simulator(World world, const SimulatorOptions& options = {});

  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Adds a robot at rest at `start`; returns its id (0, 1, ... in order).
  // FAILED_PRECONDITION when its footprint overlaps a wall or another robot.
  Result<int> AddRobot(const Pose2& start);

  // The kidnap fault: at the first physics step at or after `at`, the robot's
  // body is moved to `to` without a reading saying so (the encoders and the
  // clock run on; only the LIDAR sees another place). A target that overlaps a
  // wall is rejected now (FAILED_PRECONDITION); one that overlaps another
  // robot when it falls due is skipped and counted in kidnaps_skipped().
  // REQUIRES: 0 <= robot < num_robots().
  Status ScheduleKidnap(int robot, Time at, const Pose2& to);
  int kidnaps_done() const { return kidnaps_done_; }
  int kidnaps_skipped() const { return kidnaps_skipped_; }

  // Track speed set points (m/s, clamped to the speed limit). The motors follow
  // them within the acceleration limit until stamp + command_deadline; after
  // that the hardware watchdog ramps the tracks down to a stop.
  // REQUIRES: 0 <= robot < num_robots().
  void SetTrackCommand(int robot, double left_mps, double right_mps, Time stamp);

  // Advances simulated time by dt in whole physics steps; a remainder smaller
  // than one step carries over to the next call. REQUIRES: dt >= 0.
  void Step(Duration dt);

  // Drains one robot's outbox, oldest first.
  std::vector<SensorEvent> TakeEvents(int robot);
  // Drains every outbox, ordered by stamp, then robot id, then sensor.
  std::vector<SensorEvent> TakeAllEvents();
  // Readings lost to a full outbox since construction.
  int64_t dropped_events() const { return dropped_events_; }

  Time now() const { return now_; }
  int num_robots() const { return static_cast<int>(robots_.size()); }
  const World& world() const { return world_; }

  // The 3D world (built on world()): once attached, the LIDAR sees its
  // objects and glass panes. REQUIRES: world3d's limits are world()'s.
  void AttachWorld3D(std::shared_ptr<const World3D> world3d);
  // nullptr when none is attached.
  const World3D* world3d() const { return world3d_.get(); }

  // The Kinect's true mount on a robot (camera optical frame in the robot
  // base frame; rgbd.h); NominalCameraInRobot() until set. Only the simulator
  // knows it: the node calibrates its own estimate.
  // REQUIRES: 0 <= robot < num_robots().
  void SetCameraMount(int robot, const Eigen::Isometry3d& camera_in_robot);
  const Eigen::Isometry3d& TrueCameraMount(int robot) const { return Robot(robot).camera_mount; }
  const SimulatorOptions& options() const { return options_; }

  // Ground truth, for evaluation only: nothing a robot node may see.
  Pose2 TruePose(int robot) const { return Robot(robot).body.pose(); }
  bool BumperPressed(int robot) const { return Robot(robot).body.bumper_pressed(); }
  double DistanceTravelled(int robot) const { return Robot(robot).body.distance_travelled(); }
  TrackSpeeds ActualTrackSpeeds(int robot) const { return Robot(robot).body.track_speeds(); }
  const Battery& BatteryOf(int robot) const { return Robot(robot).battery; }

 private:
  struct RobotState {
    RobotState(int id, const Pose2& start, const SimulatorOptions& options);

    int id;
    MiniRex body;
    std::mt19937_64 rng;
    TrackEncoders encoders;
    Battery battery;
    Time command_expiry;  // Watchdog: stop from this time on.
    bool reported_bumper = false;
    Time next_scan, next_odometry, next_sonar, next_battery, next_rgbd;
    Eigen::Isometry3d camera_mount = NominalCameraInRobot();
    std::deque<SensorEvent> outbox;
  };

  const RobotState& Robot(int robot) const;
  void PhysicsStep();
  void ProduceReadings(RobotState& robot);
  void Push(RobotState& robot, SensorReading reading);
  std::vector<Pose2> OtherBodies(int robot) const;
  bool Collides(int robot, const Pose2& pose) const;

  World world_;
  std::shared_ptr<const World3D> world3d_;
  SimulatorOptions options_;
  std::vector<RobotState> robots_;
  Time now_;
  Time target_;  // now_ plus the carried-over remainder.
  int64_t dropped_events_ = 0;
  struct Kidnap {
    int robot;
    Time at;
    Pose2 to;
  };
  std::vector<Kidnap> kidnaps_;  // Pending, in scheduling order.
  int kidnaps_done_ = 0;
  int kidnaps_skipped_ = 0;
};

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_SIMULATOR_H_
