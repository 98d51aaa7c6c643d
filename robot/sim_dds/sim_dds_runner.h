// The simulator's DDS adapter, what `cartomatic-sim run` runs: the simulator
// behind the DDS sensor topics (docs/simulator.md, "cartomatic-sim run";
// docs/protocol.md, "Lockstep").
//
// Per robot it publishes LaserScan, TrackOdometry, BatteryState, Proximity
// (sonars + bumper), GroundTruthPose and, when the scenario enables it,
// RgbdImage (the simulated Kinect, scenario key rgbd), and SimClock after every control
// period; it applies TrackCommand samples with their stamps, so the
// simulator's watchdog stops a robot whose commands stop. Lockstep (speed 0):
// after each period it waits for every attached robot's answer to the clock;
// free run (speed > 0): paced by RealTimePacer, commands applied as they come.
#ifndef CARTOMATIC_ROBOT_SIM_DDS_SIM_DDS_RUNNER_H_
#define CARTOMATIC_ROBOT_SIM_DDS_SIM_DDS_RUNNER_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "robot/sim/simulator.h"
#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/dds/conversions.h"
#include "shared/dds/counters.h"
#include "shared/dds/dds_loop.h"
#include "shared/dds/endpoints.h"
#include "shared/dds/participant.h"
#include "shared/dds/rgbd_conversions.h"
#include "shared/msgs/cartomatic.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::sim_dds {

struct SimRunOptions {
  uint32_t domain_id = 0;            // DDS domain.
  std::optional<Duration> duration;  // Simulated time to run; none = the scenario's limit.
  Duration control_period = std::chrono::milliseconds(50);        // Step and SimClock period.
  Duration ground_truth_period = std::chrono::milliseconds(100);  // GroundTruthPose, 10 Hz.
  // Lockstep: wall time an attached robot has to answer a SimClock before it
  // is detached.
  std::chrono::milliseconds lockstep_timeout{2000};
  // Robots to wait for at t = 0 before running; -1 = all in lockstep, none in free run.
  int wait_robots = -1;
  std::chrono::milliseconds attach_timeout{60000};  // Wall time of that wait.
  // Issue 17 §3 (docs/protocol.md "Lockstep"), in lockstep only: also hold at
  // t = 0 until a start MissionCommand is seen and every attached robot it
  // addresses has reported a RobotState that is not idle (within attach_timeout), and
  // hold (paused clocks, until shut down) from the first step at or after
  // end_hold_delay past the last final RobotState of the attached robots, so
  // that a mission starts and ends at the same simulated times on every run.
  bool mission_holds = false;
  Duration end_hold_delay = std::chrono::milliseconds(500);  // = the runner's tile_delay.
  // Wall period of SimClock repeats while holding or waiting for answers (a
  // best-effort clock sample may be lost).
  std::chrono::milliseconds clock_repeat{100};
  bool log = true;  // Progress and attach/detach lines on stderr.
};

// Not thread-safe: one thread creates it and calls Run; the DDS samples are
// taken on that same thread (DdsLoop::RunOnce), so the simulator needs no lock.
// `shutdown` is borrowed and must outlive the runner.
class SimDdsRunner {
 public:
  static Result<std::unique_ptr<SimDdsRunner>> Create(LoadedScenario world,
                                                      const SimRunOptions& options,
                                                      const process::ShutdownSignal* shutdown);
  SimDdsRunner(const SimDdsRunner&) = delete;
  SimDdsRunner& operator=(const SimDdsRunner&) = delete;
  ~SimDdsRunner();

  // Runs until the duration or time limit (simulated) or a shutdown request.
  Status Run();

  // Simulated and wall seconds, real-time factor, per-robot distance and
  // attachment, dropped samples and bytes written per topic.
  nlohmann::json Stats() const;

 private:
  struct RobotLink {
    bool attached = false;
    Time answered = Time::min();  // Latest TrackCommand stamp.
    int64_t commands = 0;         // Valid commands applied.
    int64_t detached_count = 0;   // Lockstep timeouts.
    std::vector<float> sonar_ranges;
    bool bumper_pressed = false;
  };

  SimDdsRunner(LoadedScenario world, const SimRunOptions& options,
               const process::ShutdownSignal* shutdown);
  Status Wire();
  void OnCommand(const dds::RobotSample<dds::TrackCommand>& command);
  Status Hold();
  Status WaitForAnswers();
  Status PaceFreeRun(std::chrono::steady_clock::time_point run_start);
  void PublishPeriod();
  void PublishClock(bool paused);
  template <typename T>
  void Write(const dds::Sample<T>& sample);
  // A per-robot sensor topic's sample, on `robot`'s own topic (topic_names.h).
  template <typename T>
  void WriteSensor(int robot, const dds::Sample<T>& sample);
  int AttachedCount() const;
  Duration WallSince(std::chrono::steady_clock::time_point t) const;

  sim::Scenario scenario_;
  std::string source_;
  SimRunOptions options_;
  const process::ShutdownSignal* shutdown_;
  sim::Simulator simulator_;
  std::vector<RobotLink> links_;
  Time next_ground_truth_;
  bool start_seen_ = false;  // A start MissionCommand arrived (mission_holds).
  bool abort_seen_ = false;  // An abort MissionCommand arrived.
  // Issue 17 §3: the stamp of each robot's first final RobotState.
  std::vector<std::optional<Time>> final_at_;
  // Issue 17 §3: the robots a start addressed, and those whose RobotState has
  // since left idle. The start hold lasts until every attached robot addressed
  // has: the start and the first clock after the hold come from different
  // writers, so a node could otherwise take that clock before the start.
  std::vector<bool> start_addressed_;
  std::vector<bool> started_;
  bool EveryAddressedRobotStarted() const;
  // Whether every attached robot is final and end_hold_delay has passed.
  bool EndHoldDue() const;
  Status HoldAtEnd();
  std::string stop_reason_ = "not started";
  double hold_wall_s_ = 0.0;
  double run_wall_s_ = 0.0;
  int64_t write_errors_ = 0;
  std::string last_write_error_;

  dds::DropCounter drops_;
  dds::BytesCounter bytes_;
  using Endpoints =
      dds::Endpoints<dds::Reads<cartomatic_msgs_TrackCommand, cartomatic_msgs_MissionCommand,
                                cartomatic_msgs_RobotState>,
                     dds::Writes<cartomatic_msgs_SimClock, cartomatic_msgs_GroundTruthPose>>;
  // Issue 17 §1: one set of sensor writers per robot, each on that robot's
  // own topics (docs/protocol.md "Per-robot data paths").
  using SensorEndpoints =
      dds::Endpoints<dds::Reads<>,
                     dds::Writes<cartomatic_msgs_LaserScan, cartomatic_msgs_TrackOdometry,
                                 cartomatic_msgs_BatteryState, cartomatic_msgs_Proximity,
                                 cartomatic_msgs_RgbdImage>>;
  // Declaration order = destruction in reverse: the loop and the endpoints go
  // before the participant.
  std::optional<dds::Participant> participant_;
  std::unique_ptr<Endpoints> endpoints_;
  std::vector<std::unique_ptr<SensorEndpoints>> sensors_;  // By robot id.
  std::unique_ptr<dds::DdsLoop> loop_;
};

}  // namespace cartomatic::sim_dds

#endif  // CARTOMATIC_ROBOT_SIM_DDS_SIM_DDS_RUNNER_H_
