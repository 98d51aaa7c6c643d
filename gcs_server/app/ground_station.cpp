#include "gcs_server/app/ground_station.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "gcs_server/fleet/tile_frame.h"
#include "shared/core/range_encoding.h"
#include "shared/io/ros_map.h"
#include "shared/io/zip_archive.h"
#include "shared/mapping/grid_tiles.h"

namespace cartomatic::gcs {

using mapping::VersionedTile;

namespace {

using nlohmann::json;

constexpr char kGlobalLayer[] = "global";

json Nullable(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json PointJson(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

// Rounds for the wire: millimetres and milliradians are plenty for a display.
double Round(double v, double step) { return std::round(v / step) * step; }

std::string MissionName(int64_t id) { return "mission-" + std::to_string(id); }

// An event row (designated initializers would leave fields to the compiler's warnings).
EventRow MakeEvent(int64_t mission, std::string kind, std::string message,
                   std::optional<int> robot = std::nullopt, std::string severity = "info",
                   std::string who = "system", double t = 0.0) {
  EventRow e;
  e.mission = mission;
  e.kind = std::move(kind);
  e.message = std::move(message);
  e.robot = robot;
  e.severity = std::move(severity);
  e.who = std::move(who);
  e.t = t;
  return e;
}

// A stored tile version as the map and the wire carry it.
VersionedTile TileOfRow(const TileRow& r) {
  VersionedTile v;
  v.tile.key = {r.tx, r.ty};
  v.tile.level = r.level;
  v.tile.version = r.version;
  v.tile.resolution = r.resolution;
  v.tile.cells = r.cells;
  v.t = r.t;
  return v;
}

OutgoingCommand Command(OutgoingCommand::Kind kind, int64_t mission, int robot,
                        double time_limit_s = 0.0, std::string strategy = {}) {
  OutgoingCommand c;
  c.kind = kind;
  c.mission_id = static_cast<uint32_t>(mission);
  c.robot = robot;
  c.time_limit_s = time_limit_s;
  c.strategy = std::move(strategy);
  return c;
}

}  // namespace

GroundStation::GroundStation(std::unique_ptr<MissionStore> store, CommandSink commands,
                             const Clock* clock, const GroundStationOptions& options)
    : options_(options),
      store_(std::move(store)),
      commands_(std::move(commands)),
      clock_(clock),
      fleet_(options.fleet) {}

GroundStation::~GroundStation() { (void)store_->Flush(); }

void GroundStation::SetLiveSink(LiveOutput* sink) {
  std::lock_guard<std::mutex> lock(mu_);
  live_ = sink;
}

int64_t GroundStation::WallMs() const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Status GroundStation::Resume() {
  Result<std::vector<MissionRow>> missions = store_->ListMissions();
  if (!missions.ok()) return missions.status();
  Outbox out;
  std::lock_guard<std::mutex> lock(mu_);
  for (const MissionRow& row : *missions) {
    if (row.state != "running") continue;
    if (live_mission_) {
      // Only the newest running mission can be resumed; older ones were cut off.
      MissionRow closed = row;
      closed.state = "aborted";
      closed.end_reason = "server_restart";
      CARTO_RETURN_IF_ERROR(store_->UpdateMission(closed));
      continue;
    }
    auto live = std::make_unique<Live>(options_.map);
    live->row = row;
    live->plan = MissionPlan{row.robots, row.time_limit_s, row.started_t.value_or(0.0)};
    Result<std::vector<KeyframeRow>> keyframes = store_->Keyframes(row.id);
    if (!keyframes.ok())
      return keyframes.status().WithContext("resuming mission " + std::to_string(row.id));
    std::vector<KeyframeRow> ordered = std::move(keyframes).value();
    std::sort(ordered.begin(), ordered.end(),
              [](const KeyframeRow& a, const KeyframeRow& b) { return a.t < b.t; });
    for (const KeyframeRow& k : ordered) {
      LaserScan scan;
      scan.angle_min = k.angle_min;
      scan.angle_increment = k.angle_increment;
      scan.range_min = k.range_min;
      scan.range_max = k.range_max;
      scan.ranges.reserve(k.ranges_mm.size());
      for (uint16_t mm : k.ranges_mm) scan.ranges.push_back(DecodeRangeMm(mm, k.range_max));
      (void)live->map.Insert(k.pose, scan, k.t);
      now_t_ = std::max(now_t_, k.t);
    }
    Result<std::vector<TileRow>> stored = store_->LatestTiles(row.id, kGlobalLayer);
    if (!stored.ok()) return stored.status();
    uint64_t max_version = 0;
    for (const TileRow& t : *stored) max_version = std::max(max_version, t.version);
    live->map.ResumeVersionsAbove(max_version);
    live->next_coverage_t = now_t_;
    live_mission_ = std::move(live);
    FlushTiles(&out);  // The rebuilt map: stored as new versions, served at once.
    RecordEvent(MakeEvent(row.id, "mission",
                          "server restarted: mission " + std::to_string(row.id) + " resumed with " +
                              std::to_string(ordered.size()) + " stored keyframes"),
                &out);
  }
  return Status::Ok();
}

// --- inputs ---------------------------------------------------------------

void GroundStation::OnRobotState(const RobotSnapshot& state) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    now_t_ = std::max(now_t_, state.t);
    fleet_changed_ = true;
    RecordFleetEvents(fleet_.OnState(state, clock_->Now()), &out);
    if (live_mission_) {
      Live& live = *live_mission_;
      const bool taking_part =
          std::count(live.plan.robots.begin(), live.plan.robots.end(), state.id) > 0;
      double& next = live.next_pose_t[state.id];
      if (taking_part && state.t >= next) {
        store_->AppendPose({live.row.id, state.id, state.t, state.pose, state.mode});
        next = state.t + options_.pose_period_s;
      }
    }
  }
  Send(std::move(out));
}

void GroundStation::OnRobotLost(int robot, const std::string& reason) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    RecordFleetEvents(fleet_.OnLost(robot, reason), &out);
  }
  Send(std::move(out));
}

void GroundStation::OnKeyframe(int robot, uint32_t seq, double t, const Pose2& pose,
                               const LaserScan& scan) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    now_t_ = std::max(now_t_, t);
    if (!live_mission_) {
      auto& kept = idle_keyframes_[robot];
      kept.emplace_back(pose, scan);
      while (kept.size() > options_.idle_keyframes) kept.pop_front();
      return;
    }
    Live& live = *live_mission_;
    if (Status s = live.map.Insert(pose, scan, t); !s.ok()) {
      RecordEvent(MakeEvent(live.row.id, "alert",
                            "keyframe " + std::to_string(seq) + " of robot " +
                                std::to_string(robot) + " refused: " + s.message(),
                            robot, "warning", "system", t),
                  &out);
    } else {
      KeyframeRow row;
      row.mission = live.row.id;
      row.robot = robot;
      row.seq = seq;
      row.t = t;
      row.pose = pose;
      row.angle_min = scan.angle_min;
      row.angle_increment = scan.angle_increment;
      row.range_min = static_cast<float>(scan.range_min);
      row.range_max = static_cast<float>(scan.range_max);
      row.ranges_mm.reserve(scan.ranges.size());
      for (float r : scan.ranges) {
        row.ranges_mm.push_back(EncodeRangeMm(r, scan.range_min, scan.range_max));
      }
      store_->AppendKeyframe(std::move(row));
    }
  }
  Send(std::move(out));
}

void GroundStation::OnRobotTile(int robot, const MapTile& tile, double t) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!live_mission_) return;
  TileRow row{.mission = live_mission_->row.id,
              .layer = "robot/" + std::to_string(robot),
              .level = tile.level,
              .tx = tile.key.tx,
              .ty = tile.key.ty,
              .version = tile.version,
              .t = t,
              .resolution = tile.resolution,
              .cells = tile.cells};
  store_->AppendTile(std::move(row));
}

void GroundStation::OnGroundTruth(int robot, double t, const Pose2& pose) {
  std::lock_guard<std::mutex> lock(mu_);
  truth_[robot] = {t, pose};
}

void GroundStation::SetDroppedSamples(uint64_t dropped) {
  std::lock_guard<std::mutex> lock(mu_);
  dropped_samples_ = dropped;
}

// --- timer ------------------------------------------------------------------

void GroundStation::Tick() {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const Time wall = clock_->Now();
    RecordFleetEvents(fleet_.Tick(wall), &out);
    if (live_mission_) {
      FlushTiles(&out);
      Live& live = *live_mission_;
      if (now_t_ >= live.next_coverage_t) {
        live.row.explored_m2 = live.map.ExploredArea();
        if (options_.reference_area_m2 > 0) {
          live.row.coverage = std::min(1.0, live.map.FreeArea() / options_.reference_area_m2);
        }
        const double elapsed = now_t_ - live.plan.started_t;
        store_->AppendCoverage(
            {live.row.id, now_t_, elapsed, live.row.explored_m2, live.row.coverage});
        out.texts.push_back(json{{"type", "coverage"},
                                 {"t", now_t_},
                                 {"elapsed_s", elapsed},
                                 {"explored_m2", live.row.explored_m2},
                                 {"fraction", Nullable(live.row.coverage)}}
                                .dump());
        live.next_coverage_t = now_t_ + options_.coverage_period_s;
      }
      if (wall >= next_frontiers_) {
        json points = json::array();
        for (const Eigen::Vector2d& f : live.map.FrontierCentroids()) {
          points.push_back(json::array({Round(f.x(), 0.01), Round(f.y(), 0.01)}));
        }
        frontiers_text_ = json{{"type", "frontiers"}, {"t", now_t_}, {"points", points}}.dump();
        out.texts.push_back(frontiers_text_);
        next_frontiers_ = wall + FromSeconds(options_.frontier_period_s);
      }
      if (std::optional<std::string> reason = MissionEndReason(live.plan, fleet_, now_t_)) {
        if (*reason == "time_limit") {
          out.commands.push_back(Command(OutgoingCommand::Kind::kAbort, live.row.id, -1));
        }
        EndMission(*reason, &out);
      }
    }
    json fleet = FleetJsonLocked();
    fleet["type"] = "fleet";
    out.fleet = fleet.dump();
    fleet_changed_ = false;
  }
  Send(std::move(out));
}

void GroundStation::PublishFleetIfChanged() {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!fleet_changed_) return;
    json fleet = FleetJsonLocked();
    fleet["type"] = "fleet";
    out.fleet = fleet.dump();
    fleet_changed_ = false;
  }
  Send(std::move(out));
}

void GroundStation::FlushTiles(Outbox* out) {
  Live& live = *live_mission_;
  std::vector<VersionedTile> changed = live.map.TakeChanged();
  if (changed.empty()) return;
  for (const VersionedTile& v : changed) {
    store_->AppendTile({.mission = live.row.id,
                        .layer = kGlobalLayer,
                        .level = 0,
                        .tx = v.tile.key.tx,
                        .ty = v.tile.key.ty,
                        .version = v.tile.version,
                        .t = v.t,
                        .resolution = v.tile.resolution,
                        .cells = v.tile.cells});
  }
  // Frames of at most 64 tiles (~260 kB) so one frame never hogs a socket.
  for (size_t k = 0; k < changed.size(); k += 64) {
    std::vector<VersionedTile> part(changed.begin() + k,
                                    changed.begin() + std::min(changed.size(), k + 64));
    out->tile_frames.push_back(EncodeTileFrame(static_cast<uint32_t>(live.row.id), part));
  }
  out->tile_mission = live.row.id;
}

void GroundStation::EndMission(const std::string& reason, Outbox* out) {
  Live& live = *live_mission_;
  FlushTiles(out);
  live.row.state = reason == "aborted" ? "aborted" : "finished";
  live.row.end_reason = reason;
  live.row.ended_t = now_t_;
  live.row.explored_m2 = live.map.ExploredArea();
  if (options_.reference_area_m2 > 0) {
    live.row.coverage = std::min(1.0, live.map.FreeArea() / options_.reference_area_m2);
  }
  if (Status s = store_->UpdateMission(live.row); !s.ok()) {
    std::fprintf(stderr, "gcs-server: %s\n", s.ToString().c_str());
  }
  RecordEvent(MakeEvent(live.row.id, "mission",
                        "mission " + std::to_string(live.row.id) + " " + live.row.state + " (" +
                            reason + ")",
                        std::nullopt, "info", "system", now_t_),
              out);
  out->texts.push_back(json{{"type", "mission"}, {"mission", MissionJson(live.row)}}.dump());
  (void)store_->Flush();
  live_mission_.reset();
}

void GroundStation::RecordEvent(EventRow row, Outbox* out) {
  row.wall_ms = WallMs();
  if (row.t == 0.0) row.t = now_t_;
  if (row.who.empty()) row.who = "system";
  row.id = store_->AppendEvent(row);
  json event{{"id", row.id},          {"wall_ms", row.wall_ms},   {"t", row.t},
             {"kind", row.kind},      {"severity", row.severity}, {"who", row.who},
             {"message", row.message}};
  event["robot"] = row.robot ? json(*row.robot) : json(nullptr);
  event["mission"] = row.mission;
  out->texts.push_back(json{{"type", "event"}, {"event", event}}.dump());
}

void GroundStation::RecordFleetEvents(const std::vector<FleetEvent>& events, Outbox* out) {
  for (const FleetEvent& e : events) {
    RecordEvent(
        MakeEvent(live_mission_ ? live_mission_->row.id : 0, e.kind, e.message,
                  e.robot == kWholeFleet ? std::nullopt : std::optional<int>(e.robot), e.severity),
        out);
  }
}

void GroundStation::Send(Outbox outbox) {
  for (const OutgoingCommand& c : outbox.commands) {
    if (Status s = commands_(c); !s.ok()) {
      std::fprintf(stderr, "gcs-server: publishing a mission command failed: %s\n",
                   s.ToString().c_str());
    }
  }
  LiveOutput* sink;
  {
    std::lock_guard<std::mutex> lock(mu_);
    sink = live_;
  }
  if (sink == nullptr) return;
  for (std::string& frame : outbox.tile_frames)
    sink->PublishTiles(outbox.tile_mission, std::move(frame));
  for (std::string& text : outbox.texts) sink->PublishText(std::move(text));
  if (outbox.fleet) sink->PublishFleet(std::move(*outbox.fleet));
}

// --- JSON -------------------------------------------------------------------

json GroundStation::MissionJson(const MissionRow& row) const {
  json robots = row.robots;
  const bool live = live_mission_ && live_mission_->row.id == row.id;
  double elapsed = 0.0;
  if (row.started_t)
    elapsed = (row.ended_t ? *row.ended_t : (live ? now_t_ : *row.started_t)) - *row.started_t;
  return json{{"id", row.id},
              {"state", row.state},
              {"robots", robots},
              {"time_limit_s", row.time_limit_s},
              {"strategy", row.strategy},
              {"created_wall_ms", row.created_wall_ms},
              {"started_t", Nullable(row.started_t)},
              {"ended_t", Nullable(row.ended_t)},
              {"elapsed_s", std::max(0.0, elapsed)},
              {"end_reason", row.end_reason ? json(*row.end_reason) : json(nullptr)},
              {"explored_m2", live ? live_mission_->row.explored_m2 : row.explored_m2},
              {"coverage", Nullable(live ? live_mission_->row.coverage : row.coverage)}};
}

json GroundStation::FleetJsonLocked() const {
  const Time wall = clock_->Now();
  json robots = json::array();
  for (const auto& [id, entry] : fleet_.robots()) {
    const RobotSnapshot& s = entry.last;
    json path = json::array();
    for (const Eigen::Vector2d& p : s.path)
      path.push_back(json::array({Round(p.x(), 0.001), Round(p.y(), 0.001)}));
    json robot{{"id", id},
               {"x", Round(s.pose.x(), 0.001)},
               {"y", Round(s.pose.y(), 0.001)},
               {"theta", Round(s.pose.theta(), 0.001)},
               {"v", Round(s.v, 0.001)},
               {"w", Round(s.w, 0.001)},
               {"battery", Round(s.battery, 0.001)},
               {"mode", RobotModeName(s.mode)},
               {"alive", entry.alive && !entry.silent},
               {"last_seen_s", Round(ToSeconds(wall - entry.last_seen), 0.01)},
               {"target", s.target ? PointJson(*s.target) : json(nullptr)},
               {"path", path},
               {"distance", Round(s.distance, 0.01)},
               {"frontiers", s.frontiers},
               {"detail", entry.alive ? s.detail : entry.lost_reason}};
    if (auto it = truth_.find(id); it != truth_.end()) {
      const Pose2& p = it->second.second;
      robot["truth"] =
          json::array({Round(p.x(), 0.001), Round(p.y(), 0.001), Round(p.theta(), 0.001)});
    }
    robots.push_back(std::move(robot));
  }
  return json{{"t", now_t_},
              {"wall_ms", WallMs()},
              {"mission", live_mission_ ? MissionJson(live_mission_->row) : json(nullptr)},
              {"robots", robots},
              {"dropped_samples", dropped_samples_}};
}

// --- Backend ----------------------------------------------------------------

json GroundStation::Fleet() const {
  std::lock_guard<std::mutex> lock(mu_);
  return FleetJsonLocked();
}

json GroundStation::Missions() const {
  Result<std::vector<MissionRow>> rows = store_->ListMissions();
  std::lock_guard<std::mutex> lock(mu_);
  json list = json::array();
  if (rows.ok()) {
    for (const MissionRow& row : *rows) {
      const bool live = live_mission_ && live_mission_->row.id == row.id;
      list.push_back(MissionJson(live ? live_mission_->row : row));
    }
  }
  return json{{"missions", list}};
}

Result<MissionRow> GroundStation::FindMission(int64_t id) const {
  if (live_mission_ && live_mission_->row.id == id) return live_mission_->row;
  return store_->GetMission(id);
}

Result<json> GroundStation::Mission(int64_t id) const {
  std::lock_guard<std::mutex> lock(mu_);
  Result<MissionRow> row = FindMission(id);
  if (!row.ok()) return row.status();
  return MissionJson(*row);
}

Result<json> GroundStation::StartMission(const StartMissionRequest& request,
                                         const std::string& who) {
  Outbox out;
  json result;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (live_mission_) {
      return FailedPreconditionError("mission " + std::to_string(live_mission_->row.id) +
                                     " is running; abort it first");
    }
    const std::vector<int> robots = ChooseMissionRobots(fleet_, request.robots);
    const int alive = static_cast<int>(fleet_.AliveRobots().size());
    if (robots.empty()) {
      return UnavailableError(request.robots
                                  ? "asked for " + std::to_string(*request.robots) +
                                        " robots but " + std::to_string(alive) + " are alive"
                                  : std::string("no robot is alive"));
    }
    MissionRow row;
    row.state = "running";
    row.robots = robots;
    row.time_limit_s =
        request.time_limit_s > 0 ? request.time_limit_s : options_.default_time_limit_s;
    row.strategy = request.strategy;
    row.created_wall_ms = WallMs();
    row.started_t = now_t_;
    Result<int64_t> id = store_->CreateMission(row);
    if (!id.ok()) return id.status();
    row.id = *id;
    auto live = std::make_unique<Live>(options_.map);
    live->row = row;
    live->plan = MissionPlan{robots, row.time_limit_s, now_t_};
    live->next_coverage_t = now_t_;
    // What the robots saw while waiting (their first keyframes) starts the map.
    for (auto& [robot, kept] : idle_keyframes_) {
      if (std::count(robots.begin(), robots.end(), robot) == 0) continue;
      for (const auto& [pose, scan] : kept) (void)live->map.Insert(pose, scan, now_t_);
    }
    idle_keyframes_.clear();
    live_mission_ = std::move(live);
    const bool everyone = static_cast<int>(robots.size()) == alive;
    if (everyone) {
      out.commands.push_back(
          Command(OutgoingCommand::Kind::kStart, row.id, -1, row.time_limit_s, row.strategy));
    } else {
      for (int r : robots) {
        out.commands.push_back(
            Command(OutgoingCommand::Kind::kStart, row.id, r, row.time_limit_s, row.strategy));
      }
    }
    std::string robot_list;
    for (int r : robots) robot_list += (robot_list.empty() ? "" : ", ") + std::to_string(r);
    RecordEvent(MakeEvent(row.id, "command",
                          "start mission " + std::to_string(row.id) + " with robots " + robot_list,
                          std::nullopt, "info", who),
                &out);
    result = MissionJson(row);
    out.texts.push_back(json{{"type", "mission"}, {"mission", result}}.dump());
  }
  Send(std::move(out));
  return result;
}

Result<json> GroundStation::AbortMission(int64_t id, const std::string& who) {
  Outbox out;
  json result;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!live_mission_ || live_mission_->row.id != id) {
      Result<MissionRow> row = store_->GetMission(id);
      if (!row.ok()) return row.status();
      return FailedPreconditionError("mission " + std::to_string(id) + " is not running (" +
                                     row->state + ")");
    }
    out.commands.push_back(Command(OutgoingCommand::Kind::kAbort, id, -1));
    RecordEvent(
        MakeEvent(id, "command", "abort mission " + std::to_string(id), std::nullopt, "info", who),
        &out);
    MissionRow row = live_mission_->row;
    EndMission("aborted", &out);
    row.state = "aborted";
    row.end_reason = "aborted";
    row.ended_t = now_t_;
    Result<MissionRow> stored = store_->GetMission(id);
    result = MissionJson(stored.ok() ? *stored : row);
  }
  Send(std::move(out));
  return result;
}

Status GroundStation::StopRobot(int robot, const std::string& who) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!fleet_.Knows(robot))
      return NotFoundError("robot " + std::to_string(robot) + " is not known");
    if (!live_mission_) return FailedPreconditionError("no mission is running");
    out.commands.push_back(
        Command(OutgoingCommand::Kind::kStopRobot, live_mission_->row.id, robot));
    RecordEvent(MakeEvent(live_mission_->row.id, "command", "stop robot " + std::to_string(robot),
                          robot, "info", who),
                &out);
  }
  Send(std::move(out));
  return Status::Ok();
}

Result<Grid2D<uint8_t>> GroundStation::MissionMap(int64_t id) const {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (live_mission_ && live_mission_->row.id == id) {
      if (live_mission_->map.empty())
        return NotFoundError("mission " + std::to_string(id) + " has no map yet");
      return live_mission_->map.Encoded();
    }
  }
  Result<MissionRow> row = store_->GetMission(id);
  if (!row.ok()) return row.status();
  Result<std::vector<TileRow>> tiles = store_->LatestTiles(id, kGlobalLayer);
  if (!tiles.ok()) return tiles.status();
  if (tiles->empty()) return NotFoundError("mission " + std::to_string(id) + " has no map");
  std::vector<MapTile> mosaic;
  mosaic.reserve(tiles->size());
  for (const TileRow& t : *tiles) mosaic.push_back(TileOfRow(t).tile);
  return mapping::MosaicTiles(mosaic, tiles->front().resolution);
}

Result<Download> GroundStation::GetDownload(int64_t mission, std::string_view name) const {
  const std::string base = MissionName(mission);
  auto map_files = [&]() -> Result<std::pair<io::EncodedRosMap, std::string>> {
    Result<Grid2D<uint8_t>> grid = MissionMap(mission);
    if (!grid.ok()) return grid.status();
    Result<io::EncodedRosMap> ros = io::EncodeRosMap("map", *grid);
    if (!ros.ok()) return ros.status();
    Result<std::string> png = io::EncodePng(*grid);
    if (!png.ok()) return png.status();
    return std::make_pair(std::move(ros).value(), std::move(png).value());
  };
  auto trajectories = [&]() -> Result<std::string> {
    Result<std::vector<PoseRow>> poses = store_->Poses(mission);
    if (!poses.ok()) return poses.status();
    json robots = json::object();
    for (const PoseRow& p : *poses) {
      robots[std::to_string(p.robot)].push_back(json::array(
          {p.t, Round(p.pose.x(), 0.001), Round(p.pose.y(), 0.001), Round(p.pose.theta(), 0.001)}));
    }
    return json{{"robots", robots}}.dump();
  };
  auto coverage = [&]() -> Result<std::string> {
    Result<std::vector<CoverageRow>> rows = store_->Coverage(mission);
    if (!rows.ok()) return rows.status();
    json samples = json::array();
    for (const CoverageRow& c : *rows)
      samples.push_back(json::array({c.t, c.explored_m2, Nullable(c.fraction)}));
    return json{{"samples", samples}}.dump();
  };
  auto events = [&]() -> Result<std::string> {
    Result<std::vector<EventRow>> rows = store_->Events(mission);
    if (!rows.ok()) return rows.status();
    json list = json::array();
    for (const EventRow& e : *rows) {
      list.push_back(json{{"id", e.id},
                          {"wall_ms", e.wall_ms},
                          {"t", e.t},
                          {"kind", e.kind},
                          {"severity", e.severity},
                          {"robot", e.robot ? json(*e.robot) : json(nullptr)},
                          {"who", e.who},
                          {"message", e.message}});
    }
    return json{{"events", list}}.dump();
  };
  // Reads of the store must see what this process appended.
  (void)const_cast<MissionStore*>(store_.get())->Flush();
  {
    Result<json> m = Mission(mission);
    if (!m.ok()) return m.status();
  }
  if (name == "map.pgm" || name == "map.yaml" || name == "map.png") {
    auto files = map_files();
    if (!files.ok()) return files.status();
    if (name == "map.pgm")
      return Download{"image/x-portable-graymap", base + "-map.pgm", files->first.pgm};
    if (name == "map.yaml")
      return Download{"application/x-yaml", base + "-map.yaml", files->first.yaml};
    return Download{"image/png", base + "-map.png", files->second};
  }
  if (name == "trajectories.json" || name == "coverage.json" || name == "events.json") {
    Result<std::string> body = name == "trajectories.json" ? trajectories()
                               : name == "coverage.json"   ? coverage()
                                                           : events();
    if (!body.ok()) return body.status();
    return Download{"application/json", base + "-" + std::string(name), std::move(body).value()};
  }
  if (name == "bundle.zip") {
    uint16_t dos_time = 0, dos_date = 0;
    io::DosDateTime(WallMs() / 1000, &dos_time, &dos_date);
    io::ZipWriter zip(dos_time, dos_date);
    auto add = [&](const std::string& file, const std::string& body) {
      return zip.Add(base + "/" + file, body);
    };
    auto files = map_files();
    if (files.ok()) {
      CARTO_RETURN_IF_ERROR(add("map.pgm", files->first.pgm));
      CARTO_RETURN_IF_ERROR(add("map.yaml", files->first.yaml));
      CARTO_RETURN_IF_ERROR(add("map.png", files->second));
    }
    for (const auto& [file, body] :
         {std::pair{"trajectories.json", trajectories()}, std::pair{"coverage.json", coverage()},
          std::pair{"events.json", events()}}) {
      if (!body.ok()) return body.status();
      CARTO_RETURN_IF_ERROR(add(file, *body));
    }
    Result<json> m = Mission(mission);
    CARTO_RETURN_IF_ERROR(add("mission.json", m->dump(2)));
    return Download{"application/zip", base + ".zip", zip.Finish()};
  }
  return NotFoundError("no download named '" + std::string(name) + "'");
}

Result<std::string> GroundStation::Tiles(int64_t mission, std::optional<double> until) const {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (live_mission_ && live_mission_->row.id == mission && !until) {
      std::vector<VersionedTile> tiles = live_mission_->map.TilesSince(0);
      return EncodeTileFrame(static_cast<uint32_t>(mission), tiles);
    }
  }
  (void)const_cast<MissionStore*>(store_.get())->Flush();
  Result<MissionRow> row = store_->GetMission(mission);
  if (!row.ok()) return row.status();
  Result<std::vector<TileRow>> rows = store_->LatestTiles(mission, kGlobalLayer, until);
  if (!rows.ok()) return rows.status();
  std::vector<VersionedTile> tiles;
  tiles.reserve(rows->size());
  for (const TileRow& r : *rows) {
    tiles.push_back(TileOfRow(r));
  }
  return EncodeTileFrame(static_cast<uint32_t>(mission), tiles);
}

Result<LiveSnapshot> GroundStation::Subscribe(std::optional<int64_t> mission,
                                              uint64_t tiles_since) const {
  LiveSnapshot snapshot;
  int64_t id = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (mission) {
      id = *mission;
    } else if (live_mission_) {
      id = live_mission_->row.id;
    }
    if (live_mission_ && live_mission_->row.id == id) {
      snapshot.mission = id;
      std::vector<VersionedTile> tiles = live_mission_->map.TilesSince(tiles_since);
      for (size_t k = 0; k < tiles.size(); k += 64) {
        std::vector<VersionedTile> part(tiles.begin() + k,
                                        tiles.begin() + std::min(tiles.size(), k + 64));
        snapshot.tile_frames.push_back(EncodeTileFrame(static_cast<uint32_t>(id), part));
      }
      snapshot.hello = json{
          {"type", "hello"},
          {"mission", MissionJson(live_mission_->row)},
          {"server_wall_ms",
           WallMs()}}.dump();
      json fleet = FleetJsonLocked();
      fleet["type"] = "fleet";
      snapshot.fleet = fleet.dump();
      return snapshot;
    }
  }
  // Not the live mission: the last one from the store (or none at all).
  Result<std::vector<MissionRow>> rows = store_->ListMissions();
  if (!rows.ok()) return rows.status();
  std::optional<MissionRow> chosen;
  for (const MissionRow& r : *rows) {
    if (id == 0 || r.id == id) {
      chosen = r;
      break;
    }
  }
  if (id != 0 && !chosen) return NotFoundError("no mission " + std::to_string(id));
  std::lock_guard<std::mutex> lock(mu_);
  snapshot.hello = json{
      {"type", "hello"},
      {"mission", chosen ? MissionJson(*chosen) : json(nullptr)},
      {"server_wall_ms",
       WallMs()}}.dump();
  if (chosen) {
    snapshot.mission = chosen->id;
    Result<std::vector<TileRow>> tiles = store_->TilesSince(chosen->id, kGlobalLayer, tiles_since);
    if (tiles.ok()) {
      std::vector<VersionedTile> part;
      for (const TileRow& r : *tiles) {
        part.push_back(TileOfRow(r));
        if (part.size() == 64) {
          snapshot.tile_frames.push_back(EncodeTileFrame(static_cast<uint32_t>(chosen->id), part));
          part.clear();
        }
      }
      if (!part.empty())
        snapshot.tile_frames.push_back(EncodeTileFrame(static_cast<uint32_t>(chosen->id), part));
    }
  }
  json fleet = FleetJsonLocked();
  fleet["type"] = "fleet";
  snapshot.fleet = fleet.dump();
  return snapshot;
}

std::optional<int64_t> GroundStation::live_mission() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!live_mission_) return std::nullopt;
  return live_mission_->row.id;
}

double GroundStation::now_t() const {
  std::lock_guard<std::mutex> lock(mu_);
  return now_t_;
}

}  // namespace cartomatic::gcs
