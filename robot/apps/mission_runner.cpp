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

#include "robot/evaluation/coverage.h"
#include "robot/mission/mission_supervisor.h"
#include "robot/mission_run/fleet_launcher.h"
#include "robot/mission_run/mission_bus.h"
#include "robot/mission_run/mission_report.h"
#include "shared/gcs_client/station_client.h"
#include "shared/io/file_util.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::apps {
namespace {

using SteadyClock = std::chrono::steady_clock;
using mission_run::ChildRecord;

std::string SignalText(int signal) {
  const char* abbrev = sigabbrev_np(signal);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal);
}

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
  void FollowTheMission(const process::ShutdownSignal& shutdown);
  void CollectFromTheStation();
  int Finish(const process::ShutdownSignal& shutdown);
  mission_run::MissionReportInput ReportInput() const;
  int ExitCode() const;

  const sim_dds::LoadedScenario& world_;
  MissionRunOptions options_;
  int robots_ = 0;
  double reachable_m2_ = 0.0;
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

mission_run::FleetLaunchOptions Mission::LaunchOptions() const {
  mission_run::FleetLaunchOptions o;
  o.bin_dir = options_.bin_dir;
  o.out_dir = options_.out_dir;
  o.domain = options_.domain;
  o.scenario_file = options_.out_dir + "/scenario.json";
  o.starts = world_.starts;
  o.node_config = options_.node_config;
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
  o.sim_wrapper = options_.sim_wrapper;  // Issue 17 §5.
  o.robot_wrapper = options_.robot_wrapper;
  return o;
}

Status Mission::Prepare() {
  robots_ = world_.scenario.robots;
  std::error_code ec;
  for (const std::string& dir :
       {options_.out_dir, options_.out_dir + "/logs", options_.out_dir + "/trajectories"}) {
    std::filesystem::create_directories(dir, ec);
    if (ec) return UnavailableError("cannot create " + dir + ": " + ec.message());
  }
  // The simulator gets the resolved scenario: every start explicit, the map
  // path absolute (scenario.json lives in the output folder).
  sim::Scenario resolved = world_.scenario;
  resolved.starts = world_.starts;
  resolved.start_near.reset();
  if (!resolved.map_path.empty()) {
    resolved.map_path =
        std::filesystem::absolute(resolved.map_path, ec).lexically_normal().string();
  }
  CARTO_RETURN_IF_ERROR(sim_dds::WriteScenarioFile(options_.out_dir + "/scenario.json", resolved));

  // Coverage counts against what a robot's footprint can reach from the starts.
  std::vector<CellIndex> start_cells;
  for (const Pose2& p : world_.starts) {
    start_cells.push_back(world_.occupancy.limits().WorldToCell(p.translation()));
  }
  Grid2D<uint8_t> reachable =
      evaluation::ReachableArea(world_.occupancy, start_cells, options_.robot_radius);
  const double cell_area = std::pow(reachable.limits().resolution(), 2);
  reachable_m2_ = cell_area * static_cast<double>(std::count_if(reachable.data().begin(),
                                                                reachable.data().end(),
                                                                [](uint8_t v) { return v != 0; }));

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
    // CPU of the children, for those that die before their own stats.
    if (SteadyClock::now() >= next_cpu_sample) {
      launcher_->SampleCpu();
      next_cpu_sample = SteadyClock::now() + std::chrono::seconds(2);
    }
  }
  Note(supervisor_->ProgressLine());
  failure_ = supervisor_->failure();
}

void Mission::RestartCrashedStation(const ChildRecord& child) {
  // The runner supervises its station: the data folder holds the mission
  // (SQLite, committed every batch window), the nodes keep their keyframes
  // in their journals and re-send what the new station asks for.
  constexpr int kMaxStationRestarts = 3;
  ++station_crashes_;
  if (supervisor_->over() || station_crashes_ > kMaxStationRestarts) {
    supervisor_->OnStationExit(
        child.exit->ToString() +
        (station_crashes_ > kMaxStationRestarts
             ? " (restarted " + std::to_string(kMaxStationRestarts) + " times already)"
             : std::string()));
    return;
  }
  Note("restarting the ground station on " + options_.out_dir + "/gcs (restart " +
       std::to_string(station_crashes_) + " of at most " + std::to_string(kMaxStationRestarts) +
       ")");
  Result<gcs_client::StationAddress> address = launcher_->StartStation();
  if (!address.ok()) {
    supervisor_->OnStationExit("restart failed: " + address.status().ToString());
    return;
  }
  ++station_restarts_;
  station_.emplace(*address);
  Note("the ground station is back at " + station_->Url() + "; the mission goes on");
}

void Mission::StationCrash() {
  if (!options_.kill_station_at || station_crash_sent_ || !station_ ||
      !supervisor_->monitor().started()) {
    return;
  }
  const double t = supervisor_->monitor().elapsed_s();
  if (t < *options_.kill_station_at) return;
  station_crash_sent_ = true;
  Note("--kill-station-at: SIGKILL to the ground station at " + std::to_string(t) +
       " s (as a crash: the runner must restart it)");
  if (Status s = launcher_->KillStation(/*as_crash=*/true); !s.ok()) Note(s.ToString());
}

void Mission::SimCrash() {
  if (!options_.kill_sim_at || sim_crash_sent_ || !supervisor_->monitor().started()) return;
  const double t = supervisor_->monitor().elapsed_s();
  if (t < *options_.kill_sim_at) return;
  sim_crash_sent_ = true;
  Note("--kill-sim-at: SIGKILL to the simulator at " + std::to_string(t) + " s (as a crash)");
  if (Status s = launcher_->KillSimulator(); !s.ok()) Note(s.ToString());
}

void Mission::StationOutage() {
  if (!options_.station_outage || !station_ || !supervisor_->monitor().started()) return;
  const auto [down_at, down_for] = *options_.station_outage;
  const double t = supervisor_->monitor().elapsed_s();
  if (!station_killed_ && t >= down_at) {
    station_killed_ = true;
    Note("--station-outage: SIGKILL to the ground station at " + std::to_string(t) + " s");
    if (Status s = launcher_->KillStation(); !s.ok()) Note(s.ToString());
    return;
  }
  if (!station_killed_ || station_restarts_ > 0 || t < down_at + down_for) return;
  // Its exit must be recorded before a new station takes its name.
  const auto deadline = SteadyClock::now() + std::chrono::seconds(10);
  auto exited = [&] {
    for (const ChildRecord* c : launcher_->children()) {
      if (c->role == ChildRecord::Role::kStation) return c->exit.has_value();
    }
    return true;
  };
  while (!exited() && SteadyClock::now() < deadline) {
    while (const ChildRecord* c = launcher_->PollExit(/*during_mission=*/true)) HandleExit(*c);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ++station_restarts_;
  Note("--station-outage: starting the ground station again at " + std::to_string(t) + " s");
  Result<gcs_client::StationAddress> address = launcher_->StartStation();
  if (!address.ok()) {
    supervisor_->OnStationExit("restart failed: " + address.status().ToString());
    return;
  }
  station_.emplace(*address);
}

void Mission::StationLate() {
  if (!options_.station_late || !supervisor_->monitor().started()) return;
  if (station_) {
    FollowCatchUp();
    return;
  }
  if (supervisor_->monitor().elapsed_s() >= *options_.station_late) StartLateStation();
}

void Mission::StartLateStation() {
  const double t = supervisor_->monitor().elapsed_s();
  Note("--station-late: starting the ground station at " + std::to_string(t) +
       " s; it adopts the running mission");
  Result<gcs_client::StationAddress> address = launcher_->StartStation();
  if (!address.ok()) {
    supervisor_->OnStationExit("late start failed: " + address.status().ToString());
    return;
  }
  station_.emplace(*address);
  late_started_s_ = t;
  late_started_wall_ = SteadyClock::now();
  std::fprintf(stderr, "mission: ground station at %s (data in %s/gcs)\n", station_->Url().c_str(),
               options_.out_dir.c_str());
}

// Twice a second (wall) until the adopted mission holds every keyframe recorded.
void Mission::FollowCatchUp() {
  if (caught_up_s_ || SteadyClock::now() < next_catch_up_poll_) return;
  next_catch_up_poll_ = SteadyClock::now() + std::chrono::milliseconds(500);
  Result<gcs_client::StationMission> m = station_->GetMission(supervisor_->mission_id());
  if (!m.ok() || m->keyframes.empty() || !m->keyframes_complete) return;
  caught_up_s_ = supervisor_->monitor().elapsed_s() - *late_started_s_;
  caught_up_wall_s_ =
      std::chrono::duration<double>(SteadyClock::now() - *late_started_wall_).count();
  uint64_t stored = 0;
  for (const auto& k : m->keyframes) stored += k.stored;
  Note("--station-late: the station holds every keyframe recorded (" + std::to_string(stored) +
       ") " + std::to_string(*caught_up_s_) + " s (simulated) after it came up");
}

std::map<int, uint32_t> Mission::FinalCounts() const {
  std::map<int, uint32_t> finals;
  const mission::MissionMonitor& monitor = supervisor_->monitor();
  for (int r = 0; r < monitor.num_robots(); ++r) {
    const mission::RobotRecord& rec = monitor.robot(r);
    if (rec.seen && IsFinal(rec.mode)) finals[r] = rec.keyframes_recorded;
  }
  return finals;
}

bool Mission::FinalCountsStored(const gcs_client::StationMission& m) const {
  for (const auto& [robot, count] : final_counts_) {
    const auto k = std::find_if(m.keyframes.begin(), m.keyframes.end(),
                                [robot](const auto& k) { return k.robot == robot; });
    if (k == m.keyframes.end() || k->recorded < count || k->stored < count) return false;
  }
  return true;
}

void Mission::WaitForKeyframes(uint32_t id) {
  // What each robot in a final mode announced then is its final count (it
  // records no more, docs/node.md "Keeping the keyframes"): the station must
  // hold that many, not only what it has heard of so far.
  final_counts_ = FinalCounts();
  const auto deadline =
      SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                               std::chrono::duration<double>(options_.keyframe_wait_s));
  bool stored = false;
  while (true) {
    Result<gcs_client::StationMission> m = station_->GetMission(id);
    if (m.ok()) station_mission_ = *m;
    stored = station_mission_ && !station_mission_->keyframes.empty() &&
             station_mission_->keyframes_complete && FinalCountsStored(*station_mission_);
    // The downloads' map, once it holds every keyframe (its final optimisation applied).
    if ((stored && station_mission_->final_map) || SteadyClock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  keyframes_stored_ = stored;
  if (!station_mission_ || station_mission_->keyframes.empty()) {
    Note("the ground station did not report its keyframes");
    return;
  }
  std::string line;
  for (const auto& k : station_mission_->keyframes) {
    line += (line.empty() ? "" : ", ") + std::string("robot ") + std::to_string(k.robot) + " " +
            std::to_string(k.stored) + "/" + std::to_string(k.recorded);
    if (auto f = final_counts_.find(k.robot); f != final_counts_.end() && f->second != k.recorded)
      line += " (" + std::to_string(f->second) + " announced final)";
  }
  const std::string waited = " after " + std::to_string(options_.keyframe_wait_s) + " s";
  Note("ground station keyframes stored/recorded: " + line +
       (!stored ? " — MISSING keyframes" + waited
        : station_mission_->final_map
            ? " (complete, all in the final map)"
            : " (complete; the final map is NOT complete" + waited + ")"));
}

// Give the station a moment to close its mission record, then fetch the
// archive an operator would download (a real check that downloads work).
void Mission::CollectFromTheStation() {
  const uint32_t id = supervisor_->mission_id();
  const auto deadline = SteadyClock::now() + std::chrono::seconds(10);
  while (SteadyClock::now() < deadline) {
    Result<gcs_client::StationMission> m = station_->GetMission(id);
    if (m.ok() && m->state != gcs_client::StationMission::State::kRunning) break;
    // The DDS loop stays idle: the mission is over, its clock must not move on.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  WaitForKeyframes(id);
  Result<std::string> bundle = station_->DownloadBundle(id);
  Status s = bundle.status();
  if (bundle.ok()) {
    station_bundle_ = options_.out_dir + "/gcs_bundle.zip";
    s = io::WriteFileAtomically(station_bundle_, *bundle);
    if (!s.ok()) station_bundle_.clear();
  }
  if (s.ok()) {
    std::fprintf(stderr, "mission: ground station archive: %s\n", station_bundle_.c_str());
  } else {
    std::fprintf(stderr, "mission: downloading the ground station's bundle: %s\n",
                 s.ToString().c_str());
  }
  if (!s.ok() && failure_.empty()) failure_ = "ground station download: " + s.ToString();
  // Issue 19 §2: --record FILE.
  if (!options_.record_path.empty()) {
    Result<std::string> mcap = station_->DownloadMcap(id);
    Status r = mcap.ok() ? io::WriteFileAtomically(options_.record_path, *mcap) : mcap.status();
    if (r.ok()) {
      std::fprintf(stderr, "mission: recording: %s (%zu bytes)\n", options_.record_path.c_str(),
                   mcap->size());
    } else {
      std::fprintf(stderr, "mission: --record %s: %s\n", options_.record_path.c_str(),
                   r.ToString().c_str());
      if (failure_.empty()) failure_ = "--record: " + r.ToString();
    }
  }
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

}  // namespace

int RunMission(const sim_dds::LoadedScenario& world, const MissionRunOptions& options) {
  Mission mission(world, options);
  return mission.Run();
}

}  // namespace cartomatic::apps
