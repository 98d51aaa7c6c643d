// Mission's side of the ground station it supervises (mission_runner_internal.h):
// a crashed station restarted on its data folder (issue 18 §3), the station
// test hooks (crash, outage, late start and its catch-up), the wait for every
// keyframe in the final map, and the archive and recording downloaded at the
// end.
#include <cstdio>
#include <thread>

#include "robot/apps/mission_runner_internal.h"

namespace cartomatic::apps::mission_runner_internal {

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

}  // namespace cartomatic::apps::mission_runner_internal
