// The stage machine of a supervised mission (`cartomatic mission`,
// docs/operations.md "Missions"), without processes, DDS or HTTP:
//
//   startup   wait until every robot reports idle and the simulator's clock runs, then start
//             it: headless, publish the start; with a ground station, ask the station (or
//             wait for the operator) and follow the start it publishes
//   running   follow the MissionMonitor until every robot is final or lost (kAllFinished)
//             or the time limit passes (kTimeLimit); an abort from the station, the test
//             hook or a signal begin an abort
//   aborting  publish (or ask for) the abort and watch the robots stop: abort_settle of
//             simulated time once all are final, at most abort_wall_timeout of wall time
//   over      the outcome: a MissionEnd, or a RunStop when the run itself ended it
//
// Driven by events (the fleet's samples as core types, commands seen on the bus,
// process exits, a signal) and Step(); every wall-time decision reads the
// injected clock, every mission decision the simulated stamps it is given, so
// tests run it without processes and deterministically.
#ifndef CARTOMATIC_ROBOT_MISSION_MISSION_SUPERVISOR_H_
#define CARTOMATIC_ROBOT_MISSION_MISSION_SUPERVISOR_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "robot/mission/mission_monitor.h"
#include "shared/core/fleet.h"
#include "shared/core/grid2d.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::mission {

// Why the supervisor ended a run that did not end as a mission (MissionEnd).
enum class RunStop : uint8_t {
  kSimulatorEnded,    // The simulator exited cleanly (its own duration ran out).
  kSimulatorCrashed,  // The simulator died: nothing can continue.
  kStationCrashed,    // The ground station died.
  kStartupFailed,     // Not every robot came up idle within the startup timeout.
  kFailed,            // DDS failed, or the start could not be given.
};

using MissionOutcome = std::variant<MissionEnd, RunStop>;
// "all_finished", "time_limit", "aborted", "interrupted", "sim_ended", "sim_crashed",
// "gcs_crashed", "startup_failed", "failed" (summary.json, docs/operations.md).
std::string_view MissionOutcomeName(const MissionOutcome& outcome);

// What the supervisor does to the world; the mission launcher implements it
// over DDS, the station's REST API and its processes, tests with a fake.
class SupervisorActions {
 public:
  virtual ~SupervisorActions() = default;
  // Headless: a start or abort MissionCommand on the bus.
  virtual Status Publish(const MissionCommand& command) = 0;
  // With a station: ask it to start `start` (time limit, strategy) with `robots`
  // robots. kUnavailable = not ready yet (fewer live robots): retried for a while;
  // any other error ends the run.
  virtual Status RequestStart(const MissionCommand& start, int robots) = 0;
  // With a station (or a late one): ask it to abort its mission `mission_id`.
  virtual Status RequestAbort(uint32_t mission_id) = 0;
  // With operator_start: the robots are ready; tell the operator to start the
  // mission from the dashboard (once).
  virtual void PromptOperator() = 0;
  // Test hook (kill_robot_after): kill robot `robot`'s process now.
  virtual void KillRobot(int robot) = 0;
  // A line for the operator's terminal (progress, decisions).
  virtual void Note(const std::string& line) = 0;
};

struct MissionSupervisorOptions {
  MissionMonitorOptions monitor;  // Robots, coverage period and the mission's time limit.
  std::string strategy;           // Sent with the start; empty = the nodes' default.
  // A ground station starts the mission (RequestStart, or the operator with
  // operator_start) and the supervisor follows the MissionCommands it publishes.
  bool via_station = false;
  bool operator_start = false;
  // A station that starts late (`--station-late`): the supervisor starts the
  // mission over DDS itself, as headless; the station adopts it when it comes
  // up. Aborts of the mission it publishes are followed, and an abort is asked
  // of it first (published directly while it is not up).
  bool station_late = false;
  // At the startup timeout, start with the robots that came up (the others are lost).
  bool keep_going = false;
  Duration startup_timeout = std::chrono::seconds(120);    // Wall: for every robot to be idle.
  Duration abort_settle = std::chrono::seconds(2);         // Simulated: watch after an abort...
  Duration abort_wall_timeout = std::chrono::seconds(30);  // ...but at most this long (wall).
  // Issue 17 §3: once done, wait for the monitor's SettleTime at most this long (wall).
  Duration settle_wall_timeout = std::chrono::seconds(10);
  Duration progress_period = std::chrono::seconds(10);   // Simulated: a progress note.
  Duration wait_note_period = std::chrono::seconds(10);  // Wall: "waiting for" notes.
  // Wall: a start the station is not ready for (kUnavailable) is asked again
  // this often, for this long.
  Duration start_retry_period = std::chrono::milliseconds(500);
  Duration start_retry_window = std::chrono::seconds(30);
  // Wall: a start the station sends one per robot is followed this long after
  // its first command, so that the others arrive too.
  Duration addressed_start_grace = std::chrono::milliseconds(500);
  std::string logs;  // Where the processes' logs are, named in startup failures.
  // Test hooks: abort this long after the start; kill robot K's process this
  // long after the start (simulated).
  std::optional<Duration> abort_after;
  std::optional<std::pair<int, Duration>> kill_robot_after;
};

// Not thread-safe: owned by the launcher's thread, which also runs its DDS
// loop. `actions` and `wall` are borrowed and must outlive the supervisor.
class MissionSupervisor {
 public:
  enum class Stage { kStartup, kRunning, kAborting, kOver };

  // `reachable`: the floor plan's reachable area (MissionMonitor). The startup
  // timeout counts from here (wall). REQUIRES: actions and wall not null.
  MissionSupervisor(Grid2D<uint8_t> reachable, const MissionSupervisorOptions& options,
                    SupervisorActions* actions, const Clock* wall);
  MissionSupervisor(const MissionSupervisor&) = delete;
  MissionSupervisor& operator=(const MissionSupervisor&) = delete;

  // --- the fleet (converted samples) ---
  void OnClock(Time now);  // SimClock.
  // Issue 17 §3: a paused SimClock at `now` (the simulator holds; after the
  // mission, only once every node answered its last clock).
  void OnClockPaused(Time now) { paused_at_ = now; }
  Status OnRobotReport(const RobotReport& report);
  Status OnMapTile(int robot, const MapTile& tile);
  Status OnGroundTruth(int robot, const StampedPose2& pose);
  // A robot's RobotState instance was disposed (its node stopped).
  void OnRobotLost(int robot, std::string reason);
  // A robot's RobotState writer lost liveliness (MissionMonitor::OnRobotSilent).
  void OnRobotSilent(int robot, std::string reason);
  // A MissionCommand on the bus (the station's, ours or anyone's).
  void OnCommandObserved(const MissionCommand& command);

  // --- issue 17 §6: the start area moved from the station (via_station) ---
  // A placement the launcher is to act on (once each: the next call returns
  // none): one seen while the robots wait for the start.
  std::optional<StartPlacement> TakePlacement();
  // A placement seen too late (a mission started), with why; once each.
  std::optional<std::pair<StartPlacement, std::string>> TakeRefusedPlacement();
  // The launcher restarted the simulator and the nodes at new starts: the
  // monitor begins again on `reachable` (the area reachable from them), and
  // the startup timeout counts from now. REQUIRES: stage() == kStartup.
  void RestartStartup(Grid2D<uint8_t> reachable);
  // Every robot idle and the simulator's clock running (a start may be given).
  bool ReadyToStart() const;

  // --- the run ---
  void OnRobotProcessExit(int robot, std::string description);
  void OnSimulatorExit(bool clean, std::string description);
  void OnStationExit(std::string description);
  void OnTransportFailure(const Status& status);
  // SIGINT/SIGTERM (signal number): abort a running mission, end a starting
  // one. Only the first counts.
  void OnInterrupt(int signal);

  // Takes the decisions that are due (start, abort, end, notes). Call after
  // each round of events.
  void Step();
  // After the processes stopped: a last coverage sample.
  void Close() { monitor_->Finish(); }

  // --- state ---
  Stage stage() const { return stage_; }
  bool over() const { return stage_ == Stage::kOver; }
  std::optional<MissionOutcome> outcome() const { return outcome_; }
  // Why the run failed (exit code 1); empty if it did not.
  const std::string& failure() const { return failure_; }
  int interrupted_by() const { return interrupted_by_; }  // Signal, 0 if none.
  uint32_t mission_id() const { return mission_id_; }
  std::optional<Time> clock() const { return clock_; }
  // Wall seconds from the start to the end of the mission (0 before).
  double mission_wall_seconds() const;
  const MissionMonitor& monitor() const { return *monitor_; }
  // "  84 s  coverage  43.1 %  [exploring done lost]  x2.50 real time".
  std::string ProgressLine() const;

 private:
  struct ObservedStart {
    uint32_t mission_id = 0;
    std::vector<int> robots;  // Empty = every robot.
    Time first_seen{};        // Wall.
  };

  void StepStartup();
  void StepRunning();
  void StepAborting();
  void StartTimeout();
  void FollowStationStart();
  void StartMission();
  void BeginRunning();
  void BeginAbort(MissionEnd why);
  void Finish(MissionOutcome outcome);
  MissionCommand Command(MissionCommandKind kind) const;
  void Note(const std::string& line) { actions_->Note(line); }

  MissionSupervisorOptions options_;
  SupervisorActions* actions_;
  const Clock* wall_;
  std::unique_ptr<MissionMonitor> monitor_;  // New at RestartStartup().

  Stage stage_ = Stage::kStartup;
  std::optional<MissionOutcome> outcome_;
  MissionEnd pending_end_ = MissionEnd::kAborted;  // What an abort ends as.
  std::string failure_;
  int interrupted_by_ = 0;
  uint32_t mission_id_ = 1;
  std::optional<Time> clock_;  // Latest SimClock.
  Time next_progress_{};       // Simulated.

  // Wall times.
  Time wall_start_;
  Time next_wait_note_;
  std::optional<Time> wall_mission_start_;
  std::optional<Time> wall_abort_;
  std::optional<Time> wall_done_;  // Issue 17 §3: when Done() first held (wall).
  std::optional<Time> paused_at_;  // Issue 17 §3: the last paused SimClock's stamp.
  std::optional<Time> wall_over_;

  bool kill_done_ = false;
  // With a station.
  bool start_requested_ = false;
  std::optional<Time> first_start_try_;
  Time next_start_try_{};
  bool operator_prompted_ = false;
  std::optional<ObservedStart> observed_start_;
  bool observed_abort_ = false;
  // Issue 17 §6.
  std::set<uint32_t> placed_ids_;  // Placements seen (the history comes again).
  std::optional<StartPlacement> pending_place_;
  std::optional<std::pair<StartPlacement, std::string>> refused_place_;
};

}  // namespace cartomatic::mission

#endif  // CARTOMATIC_ROBOT_MISSION_MISSION_SUPERVISOR_H_
