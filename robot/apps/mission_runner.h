// `cartomatic mission`'s wiring (docs/operations.md, "Missions"): the
// processes (robot/mission_run/fleet_launcher.h), the bus (DDS endpoints
// feeding the stage machine, robot/mission/mission_supervisor.h), the station's
// REST API (shared/gcs_client/station_client.h) and, at the end, the report
// (robot/mission_run/mission_report.h).
#ifndef CARTOMATIC_ROBOT_APPS_MISSION_RUNNER_H_
#define CARTOMATIC_ROBOT_APPS_MISSION_RUNNER_H_

#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/exit_codes.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::apps {

struct MissionRunOptions {
  std::string out_dir;         // Everything is written here (created).
  std::string bin_dir;         // cartomatic-sim and minirex-node live here.
  uint32_t domain = 0;         // DDS domain of every process.
  std::string node_config;     // minirex-node --config; empty = the node's defaults.
  std::string station_config;  // gcs-server --config; empty = the station's defaults.
  double robot_radius = 0.18;  // Footprint for the reachable area (m).
  Duration coverage_period = std::chrono::seconds(2);   // Coverage sampling (simulated).
  Duration progress_period = std::chrono::seconds(10);  // Progress line (simulated).
  double lockstep_timeout_s = 10.0;    // Wall seconds a node has to answer a SimClock.
  double startup_timeout_s = 120.0;    // Wall seconds for every node to report idle.
  double stop_grace_s = 15.0;          // Wall seconds for SIGTERM before SIGKILL.
  double abort_settle_s = 2.0;         // Simulated seconds to watch the robots after an abort.
  double abort_wall_timeout_s = 30.0;  // ...but at most this long in wall time.
  // Start with the robots that came up, and do not fail the exit code when a
  // robot crashes.
  bool keep_going = false;
  // Test hooks: abort this many simulated seconds after the start; SIGKILL a
  // robot's process this many simulated seconds after the start.
  std::optional<double> abort_after_s;
  std::optional<std::pair<int, double>> kill_robot_after;
  // Test hook: SIGKILL the ground station this many simulated seconds after
  // the start (first) and start it again that many simulated seconds later
  // (second); it resumes the mission from its store.
  std::optional<std::pair<double, double>> station_outage;
  // Test hook (issue 18 §3): SIGKILL the ground station this many simulated
  // seconds after the start, as a crash: the runner's supervision restarts it.
  std::optional<double> kill_station_at;
  // Test hook (issue 18 leftovers, harden3): SIGKILL the simulator this many
  // simulated seconds after the start, as a crash. It is not restarted (a new
  // one would put every body back at its start, docs/operations.md "What a
  // crash loses"): the mission ends with outcome sim_crashed and exit code 1.
  std::optional<double> kill_sim_at;
  // Test hook: start the ground station only this many simulated seconds after
  // the start. The runner starts the mission over DDS itself (as headless) and
  // the station adopts it from the fleet's MissionCommand history
  // (docs/operations.md "A station that starts late").
  std::optional<double> station_late;
  // Fault hooks (issue 18 §6, docs/operations.md "DDS faults"): robot `0`'s
  // radio is off from `1` to `1 + 2` simulated seconds after the start
  // (minirex-node --radio-cut); the bus loses this percentage of every
  // packet (Cyclone's XmitLossiness, through CYCLONEDDS_URI for every process).
  std::optional<std::tuple<int, double, double>> radio_cut;
  std::optional<double> dds_loss_percent;
  // The simulator's CYCLONEDDS_URI under --dds-loss: the on-board links lose
  // nothing (dds/fault_config.h); empty = inherited.
  std::string sim_cyclonedds_uri;
  // Wall seconds to wait after the mission for the station to hold every
  // keyframe the robots recorded (docs/operations.md "Missions").
  double keyframe_wait_s = 60.0;

  // The ground station (gcs-server) as one more process, started before the
  // robots so that it sees every keyframe. The mission is then started through
  // its REST API — or, with operator_start, by the operator in the dashboard —
  // and the runner follows the MissionCommands it publishes.
  bool gcs = false;
  std::string gcs_bind = "127.0.0.1";
  uint16_t gcs_port = 0;  // 0 = a free port.
  // gcs-server --allow-origin, passed through (issue 19: the Foxglove web app).
  std::vector<std::string> gcs_allow_origins;
  bool operator_start = false;  // Wait for a start from the dashboard.
  bool stay_after = false;      // After the mission, keep everything up until SIGINT.
  // Issue 19 §2: when the mission ends, the station's mission.mcap is written
  // here (empty = not). Needs the ground station.
  std::string record_path;
  // Issue 17 §5, several hosts: the simulator's and the nodes' command lines
  // behind these words (mission_run::FleetLaunchOptions::sim_wrapper).
  std::vector<std::string> sim_wrapper;
  std::vector<std::string> robot_wrapper;
};

// Exit codes of `cartomatic mission`: the shared table (shared/core/exit_codes.h).
inline constexpr int kMissionOk = kExitOk;
inline constexpr int kMissionFailed = kExitFailure;  // The simulator crashed, startup or DDS.
inline constexpr int kMissionBadInput = kExitBadInput;
inline constexpr int kMissionRobotCrashed = kExitRobotCrashed;  // Completed, a node crashed.

// Runs a resolved scenario (every start explicit) to its end. Returns the exit
// code; outputs are written whenever the mission got as far as starting the
// processes. 128 + signal when interrupted (after a clean stop and the outputs).
int RunMission(const sim_dds::LoadedScenario& world, const MissionRunOptions& options);

}  // namespace cartomatic::apps

#endif  // CARTOMATIC_ROBOT_APPS_MISSION_RUNNER_H_
