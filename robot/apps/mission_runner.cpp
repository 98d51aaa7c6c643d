#include "robot/apps/mission_runner.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include "robot/apps/mission_runner_internal.h"
#include "robot/evaluation/coverage.h"
#include "robot/mission/mission_supervisor.h"
#include "robot/mission_run/fleet_launcher.h"
#include "robot/mission_run/mission_bus.h"
#include "robot/mission_run/mission_report.h"
#include "shared/gcs_client/station_client.h"
#include "shared/io/file_util.h"
#include "shared/io/ros_map.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::apps {
namespace mission_runner_internal {
namespace {

std::string SignalText(int signal) {
  const char* abbrev = sigabbrev_np(signal);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal);
}

}  // namespace

mission_run::FleetLaunchOptions Mission::LaunchOptions() const {
  mission_run::FleetLaunchOptions o;
  o.bin_dir = options_.bin_dir;
  o.out_dir = options_.out_dir;
  o.domain = options_.domain;
  o.scenario_file = options_.out_dir + "/scenario.json";
  o.starts = starts_;
  o.node_config = options_.node_config;
  o.station_config = options_.station_config;
  o.rgbd = world_.scenario.rgbd.enabled;  // The robots calibrate their Kinects (issue 14 §3).
  // Issue 16: the model the build trains (robot/apps/CMakeLists.txt), when there.
  if (o.rgbd && std::filesystem::exists(options_.bin_dir + "/objects_model.yml")) {
    o.object_model = options_.bin_dir + "/objects_model.yml";
  }
  o.lockstep_timeout_s = options_.lockstep_timeout_s;
  o.sim_cyclonedds_uri = options_.sim_cyclonedds_uri;
  if (options_.radio_cut) {
    char spec[64];
    std::snprintf(spec, sizeof(spec), "%.6g:%.6g", std::get<1>(*options_.radio_cut),
                  std::get<2>(*options_.radio_cut));
    o.radio_cut = std::make_pair(std::get<0>(*options_.radio_cut), std::string(spec));
  }
  // The mission decides when to stop; the simulator's own limit is a backstop.
  o.sim_duration = world_.scenario.time_limit + std::chrono::seconds(300);
  o.station_bind = options_.gcs_bind;
  o.station_port = options_.gcs_port;
  o.station_allow_origins = options_.gcs_allow_origins;
  o.reference_area_m2 = reachable_m2_;
  // The station refuses keyframes outside the floor plan (plus 10 m: SLAM
  // drift, beams through open doors); issue 18 §2.
  const MapLimits& limits = world_.occupancy.limits();
  constexpr double kMarginM = 10.0;
  char extent[160];
  std::snprintf(extent, sizeof extent, "%.2f,%.2f,%.2f,%.2f", limits.origin().x() - kMarginM,
                limits.origin().y() - kMarginM, limits.max().x() + kMarginM,
                limits.max().y() + kMarginM);
  o.map_extent = extent;
  // Issue 17 §6: the station checks placements against it and shows it.
  o.floor_plan = options_.out_dir + "/floor_plan.yaml";
  o.sim_wrapper = options_.sim_wrapper;  // Issue 17 §5.
  o.robot_wrapper = options_.robot_wrapper;
  return o;
}

Status Mission::WriteResolvedScenario() const {
  // The simulator gets the resolved scenario: every start explicit, the map
  // path absolute (scenario.json lives in the output folder).
  sim::Scenario resolved = world_.scenario;
  resolved.starts = starts_;
  resolved.start_near.reset();
  resolved.start_heading.reset();
  if (!resolved.map_path.empty()) {
    std::error_code ec;
    resolved.map_path =
        std::filesystem::absolute(resolved.map_path, ec).lexically_normal().string();
  }
  return sim_dds::WriteScenarioFile(options_.out_dir + "/scenario.json", resolved);
}

Grid2D<uint8_t> Mission::ReachableFromStarts() {
  // Coverage counts against what a robot's footprint can reach from the starts.
  std::vector<CellIndex> start_cells;
  for (const Pose2& p : starts_) {
    start_cells.push_back(world_.occupancy.limits().WorldToCell(p.translation()));
  }
  Grid2D<uint8_t> reachable =
      evaluation::ReachableArea(world_.occupancy, start_cells, options_.robot_radius);
  const double cell_area = std::pow(reachable.limits().resolution(), 2);
  reachable_m2_ = cell_area * static_cast<double>(std::count_if(reachable.data().begin(),
                                                                reachable.data().end(),
                                                                [](uint8_t v) { return v != 0; }));
  return reachable;
}

Status Mission::Prepare() {
  robots_ = world_.scenario.robots;
  starts_ = world_.starts;
  std::error_code ec;
  for (const std::string& dir :
       {options_.out_dir, options_.out_dir + "/logs", options_.out_dir + "/trajectories"}) {
    std::filesystem::create_directories(dir, ec);
    if (ec) return UnavailableError("cannot create " + dir + ": " + ec.message());
  }
  CARTO_RETURN_IF_ERROR(WriteResolvedScenario());
  if (options_.gcs) {  // Issue 17 §6: the floor plan the station shows and checks placements on.
    CARTO_RETURN_IF_ERROR(io::WriteRosMap(options_.out_dir, "floor_plan", world_.occupancy));
  }
  Grid2D<uint8_t> reachable = ReachableFromStarts();

  mission::MissionSupervisorOptions s;
  s.monitor.robots = robots_;
  s.monitor.coverage_period = options_.coverage_period;
  // Issue 17 §3: coverage counts tiles at their stamps, not at their arrival.
  s.monitor.tile_delay = std::chrono::milliseconds(500);
  s.monitor.time_limit = world_.scenario.time_limit;
  s.strategy = world_.scenario.strategy;
  s.via_station = options_.gcs && !options_.station_late;
  s.station_late = options_.gcs && options_.station_late.has_value();
  s.operator_start = options_.operator_start;
  s.keep_going = options_.keep_going;
  s.startup_timeout = FromSeconds(options_.startup_timeout_s);
  s.abort_settle = FromSeconds(options_.abort_settle_s);
  s.abort_wall_timeout = FromSeconds(options_.abort_wall_timeout_s);
  s.progress_period = options_.progress_period;
  s.logs = options_.out_dir + "/logs";
  if (options_.abort_after_s) s.abort_after = FromSeconds(*options_.abort_after_s);
  if (options_.kill_robot_after) {
    s.kill_robot_after = {options_.kill_robot_after->first,
                          FromSeconds(options_.kill_robot_after->second)};
  }
  supervisor_ = std::make_unique<mission::MissionSupervisor>(std::move(reachable), s, this, &wall_);
  launcher_.emplace(LaunchOptions());
  return Status::Ok();
}

Status Mission::WireDds() {
  Result<std::unique_ptr<mission_run::MissionBus>> bus =
      mission_run::MissionBus::Create(options_.domain, robots_, supervisor_.get());
  if (!bus.ok()) return bus.status();
  bus_ = std::move(bus).value();
  return Status::Ok();
}

// The station first (it must see every keyframe), then the simulator and the nodes.
Status Mission::Launch() {
  if (options_.gcs && !options_.station_late) {
    Result<gcs_client::StationAddress> address = launcher_->StartStation();
    if (!address.ok()) return address.status();
    station_.emplace(*address);
    std::fprintf(stderr, "mission: ground station at %s (data in %s/gcs)\n",
                 station_->Url().c_str(), options_.out_dir.c_str());
  }
  return launcher_->StartFleet();
}

void Mission::HandleExit(const ChildRecord& child) {
  const process::ChildExit& exit = *child.exit;
  switch (child.role) {
    case ChildRecord::Role::kStation:
      if (child.killed_by_test) {
        Note("the ground station is down (--station-outage)");
        return;
      }
      std::fprintf(stderr, "mission: the ground station stopped: %s; see %s\n",
                   exit.ToString().c_str(), child.log_path.c_str());
      RestartCrashedStation(child);
      return;
    case ChildRecord::Role::kSimulator: {
      // The world is gone: nothing can continue.
      const std::string tail = mission_run::LogTail(child.log_path, 5);
      std::fprintf(stderr, "mission: the simulator stopped: %s; see %s%s%s\n",
                   exit.ToString().c_str(), child.log_path.c_str(), tail.empty() ? "" : "\n",
                   tail.c_str());
      // Not restarted: a new simulator would put every body back at its start
      // while the nodes' maps and poses go on (docs/operations.md "What a
      // crash loses"); the mission ends here with what it has.
      if (!exit.clean()) {
        Note(
            "the simulator is not restarted (the world's state is gone with it): the mission "
            "ends as sim_crashed; the robots' maps and keyframes are kept");
      }
      supervisor_->OnSimulatorExit(exit.clean(), exit.ToString());
      // The station's mission ends with it (not "running" forever): aborted.
      if (station_ && supervisor_->mission_id() != 0) {
        if (Status s = station_->AbortMission(supervisor_->mission_id()).status(); !s.ok()) {
          Note("could not abort the ground station's mission: " + s.ToString());
        }
      }
      return;
    }
    case ChildRecord::Role::kRobot: {
      std::fprintf(stderr, "mission: %s%s; the other robots carry on\n", exit.ToString().c_str(),
                   child.killed_by_test ? " (--kill-robot-after)" : "");
      if (!child.killed_by_test) {
        const std::string tail = mission_run::LogTail(child.log_path, 3);
        if (!tail.empty())
          std::fprintf(stderr, "  %s:\n%s\n", child.log_path.c_str(), tail.c_str());
      }
      supervisor_->OnRobotProcessExit(child.robot, exit.ToString());
      return;
    }
  }
}

// One DDS round, the child exits, a signal, then the supervisor's decisions.
void Mission::FollowTheMission(const process::ShutdownSignal& shutdown) {
  SteadyClock::time_point next_cpu_sample = SteadyClock::now();
  while (!supervisor_->over()) {
    if (Result<int> handled = bus_->RunOnce(std::chrono::milliseconds(20)); !handled.ok()) {
      supervisor_->OnTransportFailure(handled.status());
      break;
    }
    while (const ChildRecord* exited = launcher_->PollExit(/*during_mission=*/true)) {
      HandleExit(*exited);
    }
    if (supervisor_->over()) break;
    if (shutdown.requested() && supervisor_->interrupted_by() == 0) {
      const int signal = shutdown.signal_number() > 0 ? shutdown.signal_number() : SIGTERM;
      std::fprintf(stderr, "mission: %s: stopping\n", SignalText(signal).c_str());
      supervisor_->OnInterrupt(signal);
    }
    supervisor_->Step();
    StationOutage();
    StationCrash();
    SimCrash();
    StationLate();
    FollowPlacements();
    // CPU of the children, for those that die before their own stats.
    if (SteadyClock::now() >= next_cpu_sample) {
      launcher_->SampleCpu();
      next_cpu_sample = SteadyClock::now() + std::chrono::seconds(2);
    }
  }
  Note(supervisor_->ProgressLine());
  failure_ = supervisor_->failure();
}

mission_run::MissionReportInput Mission::ReportInput() const {
  mission_run::MissionReportInput in;
  in.world = &world_;
  in.out_dir = options_.out_dir;
  in.domain = options_.domain;
  in.supervisor = supervisor_.get();
  in.processes = launcher_->children();
  in.received = &bus_->received();
  in.drops = &bus_->drops();
  in.wall_seconds = ToSeconds(wall_.Now().time_since_epoch());
  in.reachable_m2 = reachable_m2_;
  in.failure = failure_;
  if (station_) {
    mission_run::StationReport station;
    station.url = station_->Url();
    station.data_dir = options_.out_dir + "/gcs";
    station.bundle = station_bundle_;
    in.station = station;
    if (station_mission_) {
      in.station->keyframes = station_mission_->keyframes;
      in.station->keyframes_complete = keyframes_stored_;
      in.station->keyframes_in_map = station_mission_->keyframes_in_map;
      in.station->keyframes_refused = station_mission_->keyframes_refused;
      in.station->final_map = station_mission_->final_map;
      in.station->final_recorded = final_counts_;
    }
    in.station->restarts = station_restarts_;
    in.station->crashes = station_crashes_;
    if (late_started_s_) {
      mission_run::StationReport::Late late;
      late.started_s = *late_started_s_;
      if (station_mission_ && station_mission_->adopted) {
        late.adopted_t = ToSeconds(*station_mission_->adopted);
      }
      late.caught_up_s = caught_up_s_;
      late.caught_up_wall_s = caught_up_wall_s_;
      in.station->late = late;
    }
  }
  return in;
}

int Mission::Run() {
  process::ShutdownSignal shutdown;  // Early, so that an early Ctrl-C is not lost.
  if (Status s = Prepare(); !s.ok()) {
    std::fprintf(stderr, "mission: error: %s\n", s.ToString().c_str());
    return kMissionFailed;
  }
  if (Status s = WireDds(); !s.ok()) {
    std::fprintf(stderr, "mission: error: DDS: %s\n", s.ToString().c_str());
    return kMissionFailed;
  }
  std::string pace = "lockstep";
  if (world_.scenario.speed > 0) {
    pace = "x";
    pace += std::to_string(world_.scenario.speed);
  }
  std::fprintf(stderr, "mission: %d robots in %s, DDS domain %u, %s, outputs in %s\n", robots_,
               world_.source.c_str(), options_.domain, pace.c_str(), options_.out_dir.c_str());
  if (Status s = Launch(); !s.ok()) {
    std::fprintf(stderr, "mission: error: %s\n", s.ToString().c_str());
    launcher_->StopAll(FromSeconds(options_.stop_grace_s));
    return kMissionFailed;
  }
  FollowTheMission(shutdown);
  return Finish(shutdown);
}

// Collect from the station, (stay up), stop everything, write the outputs.
int Mission::Finish(const process::ShutdownSignal& shutdown) {
  const std::string outcome = std::string(
      mission::MissionOutcomeName(supervisor_->outcome().value_or(mission::RunStop::kFailed)));
  if (options_.station_late && options_.gcs && !station_ && supervisor_->monitor().started()) {
    Note("--station-late: the mission ended before the station's start");
    StartLateStation();  // It adopts the ended mission and collects its keyframes.
  }
  if (station_ && supervisor_->monitor().started()) CollectFromTheStation();
  if (options_.stay_after && station_ && supervisor_->interrupted_by() == 0 &&
      !shutdown.requested()) {
    std::fprintf(stderr,
                 "mission: %s. The dashboard stays up at %s for downloads; Ctrl-C to stop "
                 "everything.\n",
                 outcome.c_str(), station_->Url().c_str());
    // The DDS loop stays idle meanwhile, so that the mission's figures (its
    // clock, coverage) are those of its end, not of the wait.
    while (!shutdown.WaitFor(std::chrono::seconds(60))) {
    }
  }

  // Stop everything: SIGTERM (the nodes write their files), then SIGKILL.
  std::fprintf(stderr, "mission: %s; stopping the processes\n", outcome.c_str());
  launcher_->StopAll(FromSeconds(options_.stop_grace_s));
  supervisor_->Close();
  if (supervisor_->monitor().started()) {
    Result<mission_run::ReportResult> report = mission_run::WriteMissionReport(ReportInput());
    if (!report.ok()) {
      std::fprintf(stderr, "mission: error writing the outputs: %s\n",
                   report.status().ToString().c_str());
      if (failure_.empty()) failure_ = "outputs: " + report.status().ToString();
    } else {
      if (!report->merged_map)
        std::fprintf(stderr, "mission: no map tile arrived: no merged map\n");
      const mission::MissionMonitor& m = supervisor_->monitor();
      const std::vector<int> lost = m.LostRobots();
      std::fprintf(stderr, "mission: %s after %.0f s simulated (%.0f s wall): coverage %.1f %%",
                   outcome.c_str(), m.elapsed_s(), supervisor_->mission_wall_seconds(),
                   100.0 * m.TrustedCoverage());
      if (!lost.empty()) {
        // Never a wrong map presented as a good one (docs/operations.md).
        std::fprintf(stderr, " from the %d robots that kept track (%.1f %% with the %zu LOST)",
                     m.num_robots() - static_cast<int>(lost.size()), 100.0 * m.last_coverage(),
                     lost.size());
      }
      if (std::optional<double> t = m.TimeToCoverage(0.99)) {
        std::fprintf(stderr, ", 99 %% at %.0f s", *t);
      }
      std::fprintf(stderr, "; %s/summary.json\n", options_.out_dir.c_str());
      for (int r = 0; r < m.num_robots(); ++r) {
        const mission::RobotRecord& rec = m.robot(r);
        if (rec.losses == 0) continue;
        std::fprintf(stderr, "mission: robot %d %s: lost %d times, %.0f s in all\n", r,
                     rec.localisation == LocalisationState::kLost ? "LOST, not relocalised"
                                                                  : "was lost, relocalised",
                     rec.losses, rec.time_lost_s);
      }
      if (!report->missing_robot_files.empty()) {
        std::string list;
        for (const std::string& f : report->missing_robot_files)
          list += (list.empty() ? "" : ", ") + f;
        std::fprintf(stderr, "mission: missing robot files: %s\n", list.c_str());
      }
    }
  } else {
    // Not started: still leave what happened.
    (void)io::WriteFileAtomically(options_.out_dir + "/summary.json",
                                  mission_run::MissionSummary(ReportInput()).dump(2) + "\n");
  }
  if (!failure_.empty()) std::fprintf(stderr, "mission: error: %s\n", failure_.c_str());
  return ExitCode();
}

int Mission::ExitCode() const {
  bool robot_crashed = false;
  if (!options_.keep_going) {
    for (const ChildRecord* c : launcher_->children()) {
      robot_crashed |= c->role == ChildRecord::Role::kRobot && c->exit && !c->exit->clean() &&
                       !c->killed_by_test;
    }
  }
  return MissionExitCode(!failure_.empty(), supervisor_->interrupted_by(), robot_crashed);
}

}  // namespace mission_runner_internal

int RunMission(const sim_dds::LoadedScenario& world, const MissionRunOptions& options) {
  mission_runner_internal::Mission mission(world, options);
  return mission.Run();
}

}  // namespace cartomatic::apps
