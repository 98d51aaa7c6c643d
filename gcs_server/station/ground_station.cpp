#include "gcs_server/station/ground_station.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <utility>

#include "gcs_server/station/store_rows.h"

namespace cartomatic::gcs {
namespace {

std::string MissionName(int64_t id) { return "mission " + std::to_string(id); }

// An event row (designated initializers would leave fields to the compiler's
// warnings). A zero `t` is stamped with the mission clock when recorded.
EventRow MakeEvent(int64_t mission, std::string kind, std::string message,
                   std::optional<int> robot = std::nullopt, std::string severity = "info",
                   std::string who = "system", std::optional<Time> t = std::nullopt) {
  EventRow e;
  e.mission = mission;
  e.kind = std::move(kind);
  e.message = std::move(message);
  e.robot = robot;
  e.severity = std::move(severity);
  e.who = std::move(who);
  e.t = t ? ToSeconds(*t) : 0.0;
  return e;
}

MissionCommand Command(MissionCommandKind kind, int64_t mission, int robot = kAllRobots) {
  MissionCommand c = MissionCommand::Of(kind, robot);
  c.mission_id = static_cast<uint32_t>(mission);
  return c;
}

MissionCommand StartCommand(const MissionInfo& mission, int robot) {
  MissionCommand c = Command(MissionCommandKind::kStart, mission.id, robot);
  if (mission.time_limit > Duration::zero()) c.time_limit = mission.time_limit;
  if (!mission.strategy.empty()) c.strategy = mission.strategy;
  return c;
}

bool TakesPart(const MissionPlan& plan, int robot) {
  return std::find(plan.robots.begin(), plan.robots.end(), robot) != plan.robots.end();
}

}  // namespace

GroundStation::GroundStation(std::unique_ptr<MissionStore> store, CommandSink commands,
                             const Clock* clock, const GroundStationOptions& options)
    : options_(options),
      store_(std::move(store)),
      archive_(store_.get()),
      commands_(std::move(commands)),
      clock_(clock),
      fleet_(options.fleet),
      placements_(options.placement),
      walls_(std::make_unique<StationWalls>(options.walls, clock)) {}

GroundStation::~GroundStation() {
  // The graphs' workers call back into the station: stop them first, with
  // the lock released.
  std::shared_ptr<StationGraph> live, finishing;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (live_mission_) live = std::move(live_mission_->graph);
    if (finishing_) finishing = std::move(finishing_->graph);
  }
  live.reset();
  finishing.reset();
  (void)store_->Flush();
}

void GroundStation::SetLiveSink(LiveOutput* sink) {
  std::lock_guard<std::mutex> lock(mu_);
  live_ = sink;
}

void GroundStation::SetRequestSink(RequestSink sink) {
  std::lock_guard<std::mutex> lock(mu_);
  requests_ = std::move(sink);
}

Status GroundStation::Resume() {
  // The rebuild reads and inserts every stored keyframe: all of it outside the
  // lock, then the rebuilt mission is swapped in.
  Result<std::optional<ResumedMission>> resumed = archive_.ResumeRunning(options_.map);
  if (!resumed.ok()) return resumed.status();
  if (!*resumed) return Status::Ok();
  ResumedMission& r = **resumed;
  const int64_t id = r.info.id;
  const MissionPlan plan{r.info.robots, r.info.time_limit, r.info.started.value_or(Time())};
  // The pose graph is rebuilt from the same keyframes, in time order, on its
  // worker; its first optimisation replaces the map rebuilt here.
  std::vector<KeyframeRow> stored;
  if (options_.optimize_map) {
    Result<std::vector<KeyframeRow>> rows = store_->Keyframes(id);
    if (!rows.ok()) return rows.status().WithContext("resuming mission " + std::to_string(id));
    stored = std::move(rows).value();
    std::stable_sort(stored.begin(), stored.end(),
                     [](const KeyframeRow& a, const KeyframeRow& b) { return a.t < b.t; });
  }
  // Issue 14 §4: the 3D map from the stored RGB-D keyframes, outside the lock.
  Result<std::shared_ptr<StationMap3d>> map3d = LoadStoredMap3d(id);
  if (!map3d.ok() && map3d.status().code() != StatusCode::kNotFound) {
    // The 2D mission resumes all the same; the 3D map's download says why it has none.
    std::fprintf(stderr, "gcs-server: %s\n", map3d.status().ToString().c_str());
  }
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (map3d.ok()) KeepMap3dLocked(id, std::move(map3d).value());
    mission_clock_.AtLeast(r.newest);
    mission_now_ = mission_clock_.Now();
    KeyframeLedger ledger(plan.robots, options_.keyframes);
    for (const auto& [robot, seq] : r.stored) ledger.Accept(robot, seq);
    live_mission_ = std::make_unique<Live>(Live{std::move(r.info),
                                                plan,
                                                std::move(r.map),
                                                mission_now_,
                                                {},
                                                std::move(ledger),
                                                nullptr,
                                                0});
    live_mission_->graph = MakeGraph(id);
    if (live_mission_->graph) {
      for (const KeyframeRow& row : stored)
        live_mission_->graph->Add(row.robot, KeyframeOfRow(row));
    }
    FlushTiles(&out);  // The rebuilt map: stored as new versions, served at once.
    RecordEvent(MakeEvent(id, "mission",
                          "server restarted: " + MissionName(id) + " resumed with " +
                              std::to_string(r.keyframes) + " stored keyframes"),
                &out);
    resumed_at_ = clock_->Now();
    Post(&out);
  }
  Deliver();
  return Status::Ok();
}

// --- inputs ---------------------------------------------------------------

void GroundStation::OnRobotState(const RobotStatus& state) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    mission_now_ = mission_clock_.Observe(state.robot, state.stamp);
    fleet_changed_ = true;
    RecordFleetEvents(fleet_.OnState(state, clock_->Now()), &out);
    if (Live* m = KeyframeMission(state.robot))
      m->ledger.OnRecorded(state.robot, state.keyframes_recorded);
    if (live_mission_) {
      Live& live = *live_mission_;
      Time& next = live.next_pose[state.robot];
      if (TakesPart(live.plan, state.robot) && state.stamp >= next) {
        store_->AppendPose(
            {live.info.id, state.robot, ToSeconds(state.stamp), state.pose, state.mode});
        next = state.stamp + options_.pose_period;
      }
    }
    Post(&out);
  }
  Deliver();
}

void GroundStation::OnRobotLost(int robot, const std::string& reason) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    RecordFleetEvents(fleet_.OnLost(robot, reason), &out);
    Post(&out);
  }
  Deliver();
}

void GroundStation::OnKeyframe(int robot, const Keyframe& keyframe) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    mission_now_ = mission_clock_.Observe(robot, keyframe.stamp);
    if (!live_mission_) {
      std::deque<Keyframe>& kept = idle_keyframes_[robot];
      kept.push_back(keyframe);
      while (kept.size() > options_.idle_keyframes) kept.pop_front();
    }
    if (Live* mission = KeyframeMission(robot)) TakeKeyframe(mission, robot, keyframe, &out);
    Post(&out);
  }
  Deliver();
}

GroundStation::Live* GroundStation::KeyframeMission(int robot) {
  if (live_mission_) return live_mission_.get();
  if (finishing_ && finishing_->ledger.TakesPart(robot)) return finishing_.get();
  return nullptr;
}

void GroundStation::TakeKeyframe(Live* mission, int robot, const Keyframe& keyframe, Outbox* out) {
  // Robots of the mission: once per seq (a re-sent keyframe is a duplicate).
  // Others (not taking part) as before: into the map as they come.
  if (mission->ledger.TakesPart(robot) && !mission->ledger.Accept(robot, keyframe.seq)) return;
  // Into the map at its place in the optimised one; into the graph as the
  // robot estimated it.
  Keyframe placed = keyframe;
  if (mission->graph) placed.pose = mission->graph->Corrected(robot, keyframe);
  if (Status s = InsertKeyframe(placed, keyframe.stamp, &mission->map); !s.ok()) {
    RecordRefusedKeyframe(mission, robot, keyframe, s, out);
  } else if (mission->graph) {
    mission->graph->Add(robot, keyframe);
  }
  // Stored even when the map refused it: it was recorded, and counted.
  store_->AppendKeyframe(RowOfKeyframe(mission->info.id, robot, keyframe));
}

void GroundStation::FlushFinishing(Outbox* out) {
  if (!finishing_) return;
  const std::vector<mapping::VersionedTile> changed = finishing_->map.TakeChanged();
  for (const mapping::VersionedTile& v : changed) {
    store_->AppendTile(RowOfTile(finishing_->info.id, kGlobalLayer, v));
  }
  // What the late keyframes changed goes to the live views too, as the store
  // has it (before, only the store: the dashboard and the Foxglove channels
  // kept the tiles of the end).
  for (TileBatch& batch : SplitIntoBatches(changed)) {
    out->tiles.push_back({finishing_->info.id, std::move(batch)});
  }
  finishing_->info.keyframes = finishing_->ledger.Counts();
  finishing_->info.map_keyframes = finishing_->map.keyframes();
  finishing_->info.final_map = FinalMapComplete(*finishing_);
  if (last_ended_ && last_ended_->id == finishing_->info.id) {
    last_ended_->keyframes = finishing_->info.keyframes;
    last_ended_->map_keyframes = finishing_->info.map_keyframes;
    last_ended_->final_map = finishing_->info.final_map;
  }
}

bool GroundStation::FinalMapComplete(const Live& m) const {
  if (m.info.state == MissionState::kRunning) return false;
  if (m.refused_keyframes > 0 || !m.ledger.Complete()) return false;
  // The tiles of the map as it is are stored (EndMission, FlushFinishing);
  // the final optimisation's were stored by its swap (OnGraphMap).
  return !m.graph || m.graph->FinalApplied();
}

void GroundStation::OnRobotTile(int robot, const MapTile& tile) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!live_mission_) return;
  store_->AppendTile(RowOfTile(live_mission_->info.id, RobotLayer(robot),
                               mapping::VersionedTile{tile, ToSeconds(mission_now_)}));
}

void GroundStation::OnGroundTruth(int robot, const Pose2& pose) {
  std::lock_guard<std::mutex> lock(mu_);
  truth_[robot] = pose;
}

void GroundStation::SetDroppedSamples(uint64_t dropped) {
  std::lock_guard<std::mutex> lock(mu_);
  dropped_samples_ = dropped;
}

// --- timer ------------------------------------------------------------------

void GroundStation::Tick() {
  AdoptDue();
  Outbox out;
  // Issue 18 §2: the coverage areas and the frontier search scan the whole
  // grid; they run on a snapshot of the cells taken under the lock, outside it,
  // and their results are published (and the coverage kept) under it again.
  std::optional<mapping::MapSnapshot> snapshot;
  bool coverage_due = false;
  bool frontiers_due = false;
  int64_t snapshot_mission = 0;
  int64_t topology_mission = 0;  // walls4: the live mission's topology on the timer.
  Time sample_now{};
  Time sample_started{};
  {
    std::lock_guard<std::mutex> lock(mu_);
    const Time wall = clock_->Now();
    RecordFleetEvents(fleet_.Tick(wall), &out);
    MarkAbsentRobots(wall, &out);
    ExpirePlacementLocked(&out);  // Issue 17 §6.
    ReportClockRefusals(&out);    // harden5.
    FlushFinishing(&out);
    if (Live* m = live_mission_ ? live_mission_.get() : finishing_.get()) {
      if (requests_) out.requests = m->ledger.DueRequests(wall);
    }
    if (live_mission_) {
      if (options_.topology.on_timer) topology_mission = live_mission_->info.id;
      FlushTiles(&out);
      Live& live = *live_mission_;
      live.info.keyframes = live.ledger.Counts();
      live.info.map_keyframes = live.map.keyframes();
      live.info.refused_keyframes = live.refused_keyframes;
      if (mission_now_ >= live.next_coverage) {
        coverage_due = true;
        live.next_coverage = mission_now_ + options_.coverage_period;
      }
      if (wall >= next_frontiers_) {
        frontiers_due = true;
        next_frontiers_ = wall + options_.frontier_period;
      }
      if (coverage_due || frontiers_due) {
        snapshot = live.map.Snapshot();
        snapshot_mission = live.info.id;
        sample_now = mission_now_;
        sample_started = live.plan.started;
      }
      if (std::optional<MissionEnd> end = MissionEndReason(live.plan, fleet_, mission_now_)) {
        if (*end == MissionEnd::kTimeLimit) {
          out.commands.push_back(Command(MissionCommandKind::kAbort, live.info.id));
        }
        EndMission(*end, &out);
      }
    }
    WatchStore(wall, &out);  // Issue 18 §7.
    // With a snapshot, the fleet frame goes out after its figures (below).
    if (!snapshot) {
      out.fleet = FleetLocked(wall);
      fleet_changed_ = false;
    }
    Post(&out);
  }
  if (snapshot) {
    // Outside the lock: requests and DDS callbacks go on meanwhile.
    double explored_m2 = 0.0;
    double free_m2 = 0.0;
    if (coverage_due) {
      explored_m2 = mapping::ExploredArea(*snapshot);
      free_m2 = mapping::FreeArea(*snapshot);
    }
    std::vector<Eigen::Vector2d> frontiers;
    if (frontiers_due) frontiers = mapping::FrontierCentroids(*snapshot);
    snapshot.reset();
    std::lock_guard<std::mutex> lock(mu_);
    // The mission may have ended in this tick (its end computed its own
    // coverage): its sample is still stored, as before the end.
    Live* live =
        live_mission_ && live_mission_->info.id == snapshot_mission ? live_mission_.get() : nullptr;
    if (coverage_due) {
      std::optional<double> coverage = live ? live->info.coverage : std::nullopt;
      if (options_.reference_area_m2 > 0) {
        coverage = std::min(1.0, free_m2 / options_.reference_area_m2);
      }
      if (live) {
        live->info.explored_m2 = explored_m2;
        live->info.coverage = coverage;
      }
      const CoverageRow sample{snapshot_mission, ToSeconds(sample_now),
                               ToSeconds(sample_now - sample_started), explored_m2, coverage};
      store_->AppendCoverage(sample);
      out.messages.emplace_back(sample);
    }
    if (frontiers_due && live) {
      out.messages.emplace_back(FrontierUpdate{sample_now, std::move(frontiers)});
    }
    out.fleet = FleetLocked(clock_->Now());  // It shows the new figures.
    fleet_changed_ = false;
    Post(&out);
  }
  Deliver();
  if (topology_mission != 0) RefreshTopologyOnTimer(topology_mission);
}

void GroundStation::PublishFleetIfChanged() {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!fleet_changed_) return;
    out.fleet = FleetLocked(clock_->Now());
    fleet_changed_ = false;
    Post(&out);
  }
  Deliver();
}

void GroundStation::FlushTiles(Outbox* out) {
  Live& live = *live_mission_;
  std::vector<mapping::VersionedTile> changed = live.map.TakeChanged();
  if (changed.empty()) return;
  for (const mapping::VersionedTile& v : changed) {
    store_->AppendTile(RowOfTile(live.info.id, kGlobalLayer, v));
  }
  for (TileBatch& batch : SplitIntoBatches(changed)) {
    out->tiles.push_back({live.info.id, std::move(batch)});
  }
}

void GroundStation::UpdateCoverage(Live* live) const {
  live->info.explored_m2 = live->map.ExploredArea();
  if (options_.reference_area_m2 > 0) {
    live->info.coverage = std::min(1.0, live->map.FreeArea() / options_.reference_area_m2);
  }
}

void GroundStation::EndMission(MissionEnd end, Outbox* out) {
  Live& live = *live_mission_;
  FlushTiles(out);
  live.info.state = end == MissionEnd::kAborted ? MissionState::kAborted : MissionState::kFinished;
  live.info.end = end;
  live.info.ended = mission_now_;
  live.info.keyframes = live.ledger.Counts();
  live.info.map_keyframes = live.map.keyframes();
  live.info.refused_keyframes = live.refused_keyframes;
  UpdateCoverage(&live);
  live.info.final_map = FinalMapComplete(live);
  const MissionInfo ended = WithElapsed(live.info);
  out->mission_update = RowOfMission(ended);
  RecordEvent(MakeEvent(ended.id, "mission",
                        MissionName(ended.id) + " " + std::string(MissionStateName(ended.state)) +
                            " (" + std::string(MissionEndName(end)) + ")",
                        std::nullopt, "info", "system", mission_now_),
              out);
  out->messages.emplace_back(ended);
  last_ended_ = ended;
  // Kept for the keyframes the robots upload after the end.
  if (live.graph) live.graph->Finish();  // The final optimisation.
  finishing_ = std::move(live_mission_);
}

void GroundStation::RecordEvent(EventRow row, Outbox* out) {
  row.wall_ms = UnixMillis(clock_->Now());
  if (row.t == 0.0) row.t = ToSeconds(mission_now_);
  if (row.who.empty()) row.who = "system";
  row.id = store_->AppendEvent(row);
  out->messages.emplace_back(std::move(row));
}

void GroundStation::RecordFleetEvents(const std::vector<FleetEvent>& events, Outbox* out) {
  for (const FleetEvent& e : events) {
    RecordEvent(
        MakeEvent(live_mission_ ? live_mission_->info.id : 0, e.kind, e.message,
                  e.robot == kWholeFleet ? std::nullopt : std::optional<int>(e.robot), e.severity),
        out);
  }
}

// --- state as typed values ----------------------------------------------------

MissionInfo GroundStation::WithElapsed(MissionInfo mission) const {
  if (!mission.started) return mission;
  const bool live = live_mission_ && live_mission_->info.id == mission.id;
  const Time until = mission.ended ? *mission.ended : (live ? mission_now_ : *mission.started);
  mission.elapsed = std::max(Duration::zero(), until - *mission.started);
  return mission;
}

std::optional<MissionInfo> GroundStation::KnownMission(int64_t id) const {
  std::optional<MissionInfo> known;
  if (live_mission_ && live_mission_->info.id == id) {
    known = WithElapsed(live_mission_->info);
  } else if (last_ended_ && last_ended_->id == id) {
    known = last_ended_;
  }
  if (known) known->rgbd_keyframes = Map3dKeyframesLocked(id).value_or(0);  // Issue 14 §4.
  return known;
}

FleetState GroundStation::FleetLocked(Time wall) const {
  FleetState fleet;
  fleet.t = mission_now_;
  fleet.wall = wall;
  if (live_mission_) fleet.mission = WithElapsed(live_mission_->info);
  for (const auto& [id, entry] : fleet_.robots()) {
    FleetRobot robot;
    robot.status = entry.last;
    robot.alive = entry.alive && !entry.silent;
    robot.since_seen = wall - entry.last_seen;
    robot.detail = entry.alive ? entry.last.detail : entry.lost_reason;
    if (auto it = truth_.find(id); it != truth_.end()) robot.truth = it->second;
    fleet.robots.push_back(std::move(robot));
  }
  fleet.dropped_samples = dropped_samples_;
  fleet.store = store_health_;
  fleet.placement = placements_.last();
  return fleet;
}

// --- queries and commands ---------------------------------------------------

FleetState GroundStation::Fleet() const {
  std::lock_guard<std::mutex> lock(mu_);
  return FleetLocked(clock_->Now());
}

Result<std::vector<MissionInfo>> GroundStation::Missions() const {
  Result<std::vector<MissionInfo>> missions = archive_.Missions();
  if (!missions.ok()) return missions.status();
  std::lock_guard<std::mutex> lock(mu_);
  for (MissionInfo& mission : *missions) {
    if (std::optional<MissionInfo> known = KnownMission(mission.id)) {
      mission = std::move(*known);
    } else {
      mission.rgbd_keyframes = Map3dKeyframesLocked(mission.id);  // Issue 14 §4.
    }
  }
  return missions;
}

Result<MissionInfo> GroundStation::Mission(int64_t id) const {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (std::optional<MissionInfo> known = KnownMission(id)) return *known;
  }
  Result<MissionInfo> stored = archive_.Mission(id);
  if (stored.ok()) {
    std::lock_guard<std::mutex> lock(mu_);
    stored->rgbd_keyframes = Map3dKeyframesLocked(id);  // Issue 14 §4.
  }
  return stored;
}

Result<MissionInfo> GroundStation::StartMission(const StartMissionRequest& request,
                                                const std::string& who) {
  MissionInfo mission;
  bool everyone = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (live_mission_) {
      return FailedPreconditionError(MissionName(live_mission_->info.id) +
                                     " is running; abort it first");
    }
    if (starting_) return FailedPreconditionError("a mission is starting");
    if (placements_.placing()) {  // Issue 17 §6: the robots are restarting.
      return FailedPreconditionError("the robots are being placed (placement " +
                                     std::to_string(placements_.last()->id) +
                                     "); start once it is placed");
    }
    const std::vector<int> robots = ChooseMissionRobots(fleet_, request.robots);
    const int alive = static_cast<int>(fleet_.AliveRobots().size());
    if (robots.empty()) {
      return UnavailableError(request.robots
                                  ? "asked for " + std::to_string(*request.robots) +
                                        " robots but " + std::to_string(alive) + " are alive"
                                  : std::string("no robot is alive"));
    }
    everyone = static_cast<int>(robots.size()) == alive;
    mission.state = MissionState::kRunning;
    mission.robots = robots;
    mission.time_limit = request.time_limit && *request.time_limit > Duration::zero()
                             ? *request.time_limit
                             : options_.default_time_limit;
    mission.strategy = request.strategy;
    mission.created = clock_->Now();
    mission.started = mission_now_;
    starting_ = true;  // Until the row exists: a second start waits for it.
  }
  Result<int64_t> id = store_->CreateMission(RowOfMission(mission));
  std::unique_ptr<Live> ended;  // Destroyed (its graph's worker joined) after the lock.
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    starting_ = false;
    if (!id.ok()) return id.status();
    mission.id = *id;
    // Its start comes back from the bus: not one to adopt.
    adoption_.Ignore(static_cast<uint32_t>(mission.id));
    ended = OpenLive(mission, &out);
    if (everyone) {
      out.commands.push_back(StartCommand(mission, kAllRobots));
    } else {
      for (int r : mission.robots) out.commands.push_back(StartCommand(mission, r));
    }
    std::string robot_list;
    for (int r : mission.robots) {
      robot_list += (robot_list.empty() ? "" : ", ") + std::to_string(r);
    }
    RecordEvent(MakeEvent(mission.id, "command",
                          "start " + MissionName(mission.id) + " with robots " + robot_list,
                          std::nullopt, "info", who),
                &out);
    mission = WithElapsed(mission);
    out.messages.emplace_back(mission);
    Post(&out);
  }
  Deliver();
  return mission;
}

std::unique_ptr<GroundStation::Live> GroundStation::OpenLive(const MissionInfo& mission,
                                                             Outbox* out) {
  FlushFinishing(out);  // The last mission's late keyframes end here.
  std::unique_ptr<Live> ended = std::move(finishing_);
  auto live = std::make_unique<Live>(
      Live{mission,
           MissionPlan{mission.robots, mission.time_limit, mission.started.value_or(mission_now_)},
           mapping::GlobalMap(options_.map),
           mission_now_,
           {},
           KeyframeLedger(mission.robots, options_.keyframes),
           MakeGraph(mission.id),
           0});
  // What the robots saw while waiting (their first keyframes) starts the map.
  for (const auto& [robot, kept] : idle_keyframes_) {
    if (!TakesPart(live->plan, robot)) continue;
    for (const Keyframe& k : kept) TakeKeyframe(live.get(), robot, k, out);
  }
  idle_keyframes_.clear();
  live_mission_ = std::move(live);
  return ended;
}

Result<MissionInfo> GroundStation::AbortMission(int64_t id, const std::string& who) {
  Outbox out;
  MissionInfo aborted;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!live_mission_ || live_mission_->info.id != id) {
      if (std::optional<MissionInfo> known = KnownMission(id)) {
        return FailedPreconditionError(MissionName(id) + " is not running (" +
                                       std::string(MissionStateName(known->state)) + ")");
      }
      if (starting_) return FailedPreconditionError("a mission is starting");
      if (placements_.placing()) {  // Issue 17 §6: the robots are restarting.
        return FailedPreconditionError("the robots are being placed (placement " +
                                       std::to_string(placements_.last()->id) +
                                       "); start once it is placed");
      }
    } else {
      out.commands.push_back(Command(MissionCommandKind::kAbort, id));
      RecordEvent(MakeEvent(id, "command", "abort " + MissionName(id), std::nullopt, "info", who),
                  &out);
      EndMission(MissionEnd::kAborted, &out);
      aborted = *last_ended_;
    }
    Post(&out);
  }
  if (aborted.id == 0) {  // Not a mission this process knows: ask the store.
    Result<MissionInfo> stored = archive_.Mission(id);
    if (!stored.ok()) return stored.status();
    return FailedPreconditionError(MissionName(id) + " is not running (" +
                                   std::string(MissionStateName(stored->state)) + ")");
  }
  Deliver();
  return aborted;
}

Status GroundStation::StopRobot(int robot, const std::string& who) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!fleet_.Knows(robot))
      return NotFoundError("robot " + std::to_string(robot) + " is not known");
    if (!live_mission_) return FailedPreconditionError("no mission is running");
    const int64_t id = live_mission_->info.id;
    out.commands.push_back(Command(MissionCommandKind::kStopRobot, id, robot));
    RecordEvent(MakeEvent(id, "command", "stop robot " + std::to_string(robot), robot, "info", who),
                &out);
    Post(&out);
  }
  Deliver();
  return Status::Ok();
}

}  // namespace cartomatic::gcs
