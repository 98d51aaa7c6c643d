// The processes of a mission (docs/operations.md, "Missions"): the ground
// station (gcs-server), the simulator (cartomatic-sim run) and one minirex-node
// per robot, as children of a ProcessGroup (each in its own process group,
// killed if the mission dies), with their logs and what happened to each.
#ifndef CARTOMATIC_ROBOT_MISSION_RUN_FLEET_LAUNCHER_H_
#define CARTOMATIC_ROBOT_MISSION_RUN_FLEET_LAUNCHER_H_

#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/gcs_client/station_client.h"
#include "shared/process/process_group.h"

namespace cartomatic::mission_run {

// One child process and what happened to it.
struct ChildRecord {
  enum class Role { kSimulator, kRobot, kStation };
  std::string name;  // "sim", "robot_2", "gcs".
  Role role = Role::kSimulator;
  int robot = -1;  // kRobot: its id.
  pid_t pid = 0;
  std::string log_path;
  std::optional<double> cpu_seconds;   // Last /proc sample while it ran.
  std::optional<double> peak_rss_mib;  // VmHWM of the last /proc sample (MiB).
  std::optional<process::ChildExit> exit;
  bool exited_during_mission = false;  // Before the launcher stopped everything.
  bool killed_by_test = false;         // KillRobot.
};

struct FleetLaunchOptions {
  std::string bin_dir;  // Where cartomatic-sim, minirex-node and gcs-server are.
  // Logs go to out_dir/logs (which must exist), the nodes write out_dir/robot_N,
  // the station keeps its data in out_dir/gcs.
  std::string out_dir;
  uint32_t domain = 0;               // DDS domain of every process.
  std::string scenario_file;         // The resolved scenario the simulator runs.
  std::vector<Pose2> starts;         // One per robot (minirex-node --start).
  std::string node_config;           // minirex-node --config; empty = the node's defaults.
  std::string station_config;        // gcs-server --config; empty = the station's defaults.
  bool rgbd = false;                 // The scenario's robots have Kinects (minirex-node --rgbd).
  double lockstep_timeout_s = 10.0;  // cartomatic-sim --lockstep-timeout (wall).
  // The simulator's CYCLONEDDS_URI (the on-board links of a lossy mission,
  // dds/fault_config.h); empty = inherited like every other process.
  std::string sim_cyclonedds_uri;
  // Fault hook: robot `first` gets minirex-node --radio-cut AT:FOR (`second`).
  std::optional<std::pair<int, std::string>> radio_cut;
  // Issue 16: with rgbd, minirex-node --object-model (empty: no object detection).
  std::string object_model;
  Duration sim_duration = std::chrono::minutes(35);  // cartomatic-sim --duration (simulated).
  // The station.
  std::string station_bind = "127.0.0.1";
  uint16_t station_port = 0;  // 0 = a free port.
  // Issue 19: gcs-server --allow-origin, one per entry (e.g. the Foxglove
  // web app's https://app.foxglove.dev); empty = none.
  std::vector<std::string> station_allow_origins;
  double reference_area_m2 = 0.0;  // gcs-server --reference-area.
  // gcs-server --map-extent XMIN,YMIN,XMAX,YMAX (issue 18: the floor plan's
  // limits with a margin); empty = none.
  std::string map_extent;
  // gcs-server --floor-plan MAP.yaml (issue 17 §6: placements are checked on
  // it and the dashboard's start dialog shows it); empty = none.
  std::string floor_plan;
  Duration station_startup_timeout = std::chrono::seconds(30);  // Wall: until it answers.
  // Issue 17 §5, several hosts (docs/operations.md "Several hosts"): words put
  // before the simulator's and each node's command line, e.g. {"ip", "netns",
  // "exec", "carto_sim"}; in robot_wrapper "{robot}" stands for the robot's
  // id. The wrapper must exec the command (same pid: signals and /proc CPU
  // samples reach the program itself). Empty = run here.
  std::vector<std::string> sim_wrapper;
  std::vector<std::string> robot_wrapper;
};

// The last `lines` lines of a log file ("" if there is none), to quote when a
// child fails.
std::string LogTail(const std::string& path, int lines);

// Not thread-safe: owned by the thread that spawned the children (the main
// thread: their death signal is bound to it, process_group.h).
class FleetLauncher {
 public:
  explicit FleetLauncher(FleetLaunchOptions options);
  FleetLauncher(const FleetLauncher&) = delete;
  FleetLauncher& operator=(const FleetLauncher&) = delete;

  // The ground station, before the robots so that it sees every keyframe.
  // Returns once it answers its health check, with its address and operator
  // token; kUnavailable (quoting its log) if it exits or stays silent.
  Result<gcs_client::StationAddress> StartStation();
  // The simulator, then one node per robot.
  Status StartFleet();

  // The next child exit if there is one: recorded (during the mission or not)
  // and returned; null when none is pending.
  const ChildRecord* PollExit(bool during_mission);
  // SIGKILL to robot `robot`'s node (test hook), after a last CPU sample.
  Status KillRobot(int robot);
  // SIGKILL to the ground station (test hook); its exit is recorded as
  // killed_by_test, unless `as_crash` (issue 18 §3: the runner's supervision
  // must see it as a crash). StartStation() afterwards starts it again on
  // the same port and data folder (it resumes the running mission).
  Status KillStation(bool as_crash = false);
  // SIGKILL to the simulator (test hook, harden3), as a crash (its exit is
  // not marked killed_by_test).
  Status KillSimulator();
  // Issue 17 §6, a new start area before the start: SIGTERM to the simulator
  // and the nodes (SIGKILL after `grace`), their records and the nodes'
  // output folders dropped, then StartFleet() again with `starts` (the
  // simulator reads the scenario file, which the caller rewrote). The
  // station keeps running; an exit of it meanwhile is returned by the next
  // PollExit(). `between` (may be empty) runs after the old processes are
  // gone and before the new ones start: the caller forgets what it knew of
  // them there, so that the new nodes' first states (their only ones while
  // the simulator holds) reach the new bookkeeping. REQUIRES: starts.size()
  // is the robot count.
  Status RestartFleet(std::vector<Pose2> starts, Duration grace,
                      const std::function<void()>& between = {});
  // SIGTERM to every child (the nodes write their files), SIGKILL after
  // `grace`; records the exits.
  void StopAll(Duration grace);
  // Samples the CPU time of the children still running (/proc).
  void SampleCpu();

  // The simulator, the robots in id order, then the station.
  std::vector<const ChildRecord*> children() const;
  // REQUIRES: StartFleet() succeeded and 0 <= robot < starts.size().
  const ChildRecord& robot(int robot) const;
  bool has_station() const { return station_.has_value(); }

 private:
  Result<ChildRecord> Spawn(ChildRecord::Role role, int robot, std::string name,
                            std::vector<std::string> argv,
                            std::vector<std::pair<std::string, std::string>> env);
  ChildRecord* Find(const std::string& name);
  ChildRecord* Record(const process::ChildExit& exit, bool during_mission);

  FleetLaunchOptions options_;
  process::ProcessGroup group_;
  std::vector<ChildRecord> fleet_;  // [0] = sim, [1 + r] = robot r.
  std::optional<ChildRecord> station_;
  std::vector<process::ChildExit> pending_exits_;  // Seen by RestartFleet, for PollExit.
};

}  // namespace cartomatic::mission_run

#endif  // CARTOMATIC_ROBOT_MISSION_RUN_FLEET_LAUNCHER_H_
