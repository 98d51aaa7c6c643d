// The runner's Mission (mission_runner.h: RunMission), shared by its two
// source files: mission_runner.cpp (the run: preparation, launch, following
// the supervisor, the report) and mission_runner_station.cpp (the ground
// station it supervises: restarts, the late-station and crash test hooks,
// the keyframe wait and the downloads at the end). Private to robot/apps.
#ifndef CARTOMATIC_ROBOT_APPS_MISSION_RUNNER_INTERNAL_H_
#define CARTOMATIC_ROBOT_APPS_MISSION_RUNNER_INTERNAL_H_

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "robot/apps/mission_runner.h"
#include "robot/evaluation/coverage.h"
#include "robot/mission/mission_supervisor.h"
#include "robot/mission_run/fleet_launcher.h"
#include "robot/mission_run/mission_bus.h"
#include "robot/mission_run/mission_report.h"
#include "shared/gcs_client/station_client.h"
#include "shared/io/file_util.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::apps::mission_runner_internal {

using SteadyClock = std::chrono::steady_clock;
using mission_run::ChildRecord;

// One mission: the processes (FleetLauncher), the bus (MissionBus, feeding the
// supervisor), the station (StationClient), the stage machine
// (MissionSupervisor, to which this is the world), and the report at the end.
class Mission : public mission::SupervisorActions {
 public:
  Mission(const sim_dds::LoadedScenario& world, const MissionRunOptions& options)
      : world_(world), options_(options) {}

  int Run();

  // --- mission::SupervisorActions ---
  Status Publish(const MissionCommand& command) override { return bus_->Publish(command); }
  Status RequestStart(const MissionCommand& start, int robots) override {
    return station_->StartMission({robots, start.time_limit, start.strategy}).status();
  }
  Status RequestAbort(uint32_t mission_id) override {
    if (!station_) return UnavailableError("the ground station is not up yet (--station-late)");
    return station_->AbortMission(mission_id).status();
  }
  void PromptOperator() override {
    std::fprintf(stderr,
                 "\n  Dashboard: %s\n  Operator token: %s\n  The robots are "
                 "ready: log in and start the mission from the dashboard (Ctrl-C to quit).\n\n",
                 station_->Url().c_str(), station_->address().token.c_str());
  }
  void KillRobot(int robot) override {
    std::fprintf(stderr, "mission: --kill-robot-after: SIGKILL to robot_%d at %.1f s\n", robot,
                 supervisor_->monitor().elapsed_s());
    if (Status s = launcher_->KillRobot(robot); !s.ok()) {
      std::fprintf(stderr, "mission: %s\n", s.ToString().c_str());
    }
  }
  void Note(const std::string& line) override {
    std::fprintf(stderr, "mission: %s\n", line.c_str());
  }

 private:
  mission_run::FleetLaunchOptions LaunchOptions() const;
  Status Prepare();
  Status WireDds();
  Status Launch();
  void HandleExit(const ChildRecord& child);
  void StationOutage();  // The station_outage test hook, called every round.
  void StationCrash();   // The kill_station_at test hook, called every round.
  void SimCrash();       // The kill_sim_at test hook, called every round.
  // Issue 18 §3: a station that exited on its own is started again on the
  // same data folder (it resumes the mission), up to kMaxStationRestarts.
  void RestartCrashedStation(const ChildRecord& child);
  // The station_late test hook, called every round (and at the end, if the
  // mission ended first): starts the station; then follows its catch-up.
  void StationLate();
  void StartLateStation();
  void FollowCatchUp();
  // Waits (bounded, keyframe_wait_s) until the station holds every keyframe
  // recorded — for each robot in a final mode the count its final RobotState
  // announced — and its final map holds them all (docs/api.md "final_map").
  void WaitForKeyframes(uint32_t mission);
  // Per robot in a final mode: the keyframes_recorded of its last RobotState.
  std::map<int, uint32_t> FinalCounts() const;
  bool FinalCountsStored(const gcs_client::StationMission& m) const;
  // Issue 17 §6 (mission_runner_place.cpp): a placement from the station
  // (its MissionCommand kPlace, before the start) puts the start area
  // there: World::StartArea near the point, the simulator and the nodes
  // restarted at the new starts, "placed" reported once every robot is idle
  // again (or why not). Called every round.
  void FollowPlacements();
  void Place(const StartPlacement& place);
  Result<std::vector<Pose2>> PlacedStarts(const StartPlacement& place) const;
  void ReportPlacement(uint32_t id, bool placed, const std::string& message);
  // The scenario the simulator runs, with every start explicit (scenario.json).
  Status WriteResolvedScenario() const;
  // The floor plan's area reachable from starts_ (sets reachable_m2_).
  Grid2D<uint8_t> ReachableFromStarts();
  void FollowTheMission(const process::ShutdownSignal& shutdown);
  void CollectFromTheStation();
  int Finish(const process::ShutdownSignal& shutdown);
  mission_run::MissionReportInput ReportInput() const;
  int ExitCode() const;

  const sim_dds::LoadedScenario& world_;
  MissionRunOptions options_;
  int robots_ = 0;
  std::vector<Pose2> starts_;  // The robots' starts: the scenario's, or a placement's.
  double reachable_m2_ = 0.0;
  std::optional<uint32_t> placing_;  // A placement restarted the fleet: its id.
  SteadyClock::time_point placing_since_{};
  const WallClock wall_;
  std::unique_ptr<mission::MissionSupervisor> supervisor_;
  std::optional<mission_run::FleetLauncher> launcher_;  // From Prepare().
  std::optional<gcs_client::StationClient> station_;
  std::string station_bundle_;                                 // Downloaded archive, empty if none.
  std::optional<gcs_client::StationMission> station_mission_;  // As the station ended it.
  std::map<int, uint32_t> final_counts_;                       // FinalCounts() at the end.
  bool keyframes_stored_ = false;  // Every count, the final ones included, stored.
  bool station_killed_ = false;
  int station_restarts_ = 0;
  int station_crashes_ = 0;          // Exits of the station on its own during the mission.
  bool station_crash_sent_ = false;  // The kill_station_at test hook fired.
  bool sim_crash_sent_ = false;      // The kill_sim_at test hook fired.
  // --station-late: when the station came up (simulated s after the start),
  // and when it first held every keyframe recorded (simulated and wall s
  // after it came up).
  std::optional<double> late_started_s_;
  std::optional<SteadyClock::time_point> late_started_wall_;
  std::optional<double> caught_up_s_;
  std::optional<double> caught_up_wall_s_;
  SteadyClock::time_point next_catch_up_poll_{};
  std::string failure_;  // Why the run failed: the supervisor's, else collecting.
  std::unique_ptr<mission_run::MissionBus> bus_;  // After the supervisor it feeds.
};

}  // namespace cartomatic::apps::mission_runner_internal

#endif  // CARTOMATIC_ROBOT_APPS_MISSION_RUNNER_INTERNAL_H_
