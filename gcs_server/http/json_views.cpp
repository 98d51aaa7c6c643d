#include "gcs_server/http/json_views.h"

#include <chrono>
#include <cmath>
#include <variant>

#include "gcs_server/fleet/tile_frame.h"
#include "gcs_server/http/request_handler.h"
#include "gcs_server/station/store_rows.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

json Nullable(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json Seconds(const std::optional<Time>& t) { return t ? json(ToSeconds(*t)) : json(nullptr); }

json Point(const Eigen::Vector2d& p, double step) {
  return json::array({RoundTo(p.x(), step), RoundTo(p.y(), step)});
}

json RobotJson(const FleetRobot& robot) {
  const RobotStatus& s = robot.status;
  json path = json::array();
  for (const Eigen::Vector2d& p : s.path) path.push_back(Point(p, 0.001));
  json out{{"id", s.robot},
           {"x", RoundTo(s.pose.x(), 0.001)},
           {"y", RoundTo(s.pose.y(), 0.001)},
           {"theta", RoundTo(s.pose.theta(), 0.001)},
           {"v", RoundTo(s.linear_velocity, 0.001)},
           {"w", RoundTo(s.angular_velocity, 0.001)},
           {"battery", RoundTo(s.state_of_charge, 0.001)},
           {"mode", RobotModeName(s.mode)},
           {"alive", robot.alive},
           {"last_seen_s", RoundTo(ToSeconds(robot.since_seen), 0.01)},
           {"target", s.target ? json::array({s.target->x(), s.target->y()}) : json(nullptr)},
           {"path", path},
           {"distance", RoundTo(s.distance, 0.01)},
           {"frontiers", s.frontiers},
           {"localisation", LocalisationStateName(s.localisation)},
           {"localisation_quality", RoundTo(s.localisation_quality, 0.01)},
           {"detail", robot.detail}};
  // Issue 14 §3: the Kinect's calibration against the LIDAR ("none",
  // "running", "ok", "refused") and its residual (m RMS; 0 unless "ok").
  out["calibration"] = CalibrationStateName(s.calibration);
  out["calibration_residual"] = RoundTo(s.calibration_residual, 0.0001);
  if (robot.truth) {
    const Pose2& p = *robot.truth;
    out["truth"] =
        json::array({RoundTo(p.x(), 0.001), RoundTo(p.y(), 0.001), RoundTo(p.theta(), 0.001)});
  }
  return out;
}

// One overload per live message (std::visit).
struct MessageJson {
  json operator()(const MissionInfo& m) const {
    return {{"type", "mission"}, {"mission", MissionJson(m)}};
  }
  json operator()(const EventRow& e) const {
    json event = EventJson(e);
    event["mission"] = e.mission;
    return {{"type", "event"}, {"event", event}};
  }
  json operator()(const CoverageRow& c) const {
    return {{"type", "coverage"},
            {"t", c.t},
            {"elapsed_s", c.elapsed_s},
            {"explored_m2", c.explored_m2},
            {"fraction", Nullable(c.fraction)}};
  }
  json operator()(const FrontierUpdate& f) const {
    json points = json::array();
    for (const Eigen::Vector2d& p : f.points) points.push_back(Point(p, 0.01));
    return {{"type", "frontiers"}, {"t", ToSeconds(f.t)}, {"points", points}};
  }
};

}  // namespace

double RoundTo(double value, double step) { return std::round(value / step) * step; }

// Per robot, recorded vs stored; null when this station process did not
// follow the mission (read back from the store).
json KeyframesJson(const MissionInfo& m) {
  if (m.keyframes.empty()) return nullptr;
  json robots = json::array();
  bool complete = true;
  for (const KeyframeCount& k : m.keyframes) {
    robots.push_back({{"robot", k.robot},
                      {"recorded", k.recorded},
                      {"stored", k.stored},
                      {"missing", k.missing}});
    complete = complete && k.missing == 0;
  }
  return {{"robots", robots},
          {"complete", complete},
          {"in_map", m.map_keyframes},
          {"refused", m.refused_keyframes},
          {"final_map", m.final_map}};
}

// The station's pose graph of the mission (docs/api.md "map_optimization");
// null when this station process does not hold it (or it is off).
json MapOptimizationJson(const MissionInfo& m) {
  if (!m.optimization) return nullptr;
  const MapOptimization& o = *m.optimization;
  return {{"keyframes", o.keyframes},
          {"closures", o.closures},
          {"inter_robot_closures", o.inter_robot_closures},
          {"optimizations", o.optimizations},
          {"last_t", Seconds(o.last_t)},
          {"last_wall_ms", o.last_wall ? json(UnixMillis(*o.last_wall)) : json(nullptr)},
          {"last_solve_ms", RoundTo(o.last_solve_ms, 0.01)},
          {"max_solve_ms", RoundTo(o.max_solve_ms, 0.01)},
          {"last_rebuild_ms", RoundTo(o.last_rebuild_ms, 0.01)},
          {"queued", o.queued},
          {"submap_mb", RoundTo(o.submap_mb, 0.01)},
          {"peak_submap_mb", RoundTo(o.peak_submap_mb, 0.01)},
          {"submap_releases", o.submap_releases},
          {"final", o.final}};
}

json MissionJson(const MissionInfo& m) {
  return json{{"id", m.id},
              {"state", MissionStateName(m.state)},
              {"robots", m.robots},
              {"time_limit_s", ToSeconds(m.time_limit)},
              {"strategy", m.strategy},
              {"created_wall_ms", UnixMillis(m.created)},
              {"started_t", Seconds(m.started)},
              {"ended_t", Seconds(m.ended)},
              {"elapsed_s", ToSeconds(m.elapsed)},
              {"end_reason", m.end ? json(MissionEndName(*m.end)) : json(nullptr)},
              {"explored_m2", m.explored_m2},
              {"coverage", Nullable(m.coverage)},
              {"keyframes", KeyframesJson(m)},
              {"map_optimization", MapOptimizationJson(m)},
              {"adopted_t", Seconds(m.adopted)},
              // Issue 14 §4: 0 = no RGB-D (no map3d.ply); null = not known.
              {"rgbd_keyframes", m.rgbd_keyframes ? json(*m.rgbd_keyframes) : json(nullptr)}};
}

json MissionsJson(const std::vector<MissionInfo>& missions) {
  json list = json::array();
  for (const MissionInfo& m : missions) list.push_back(MissionJson(m));
  return json{{"missions", list}};
}

json EventJson(const EventRow& e) {
  return json{{"id", e.id},
              {"wall_ms", e.wall_ms},
              {"t", e.t},
              {"kind", e.kind},
              {"severity", e.severity},
              {"robot", e.robot ? json(*e.robot) : json(nullptr)},
              {"who", e.who},
              {"message", e.message}};
}

// Issue 18 §7: the store's health (a full disk), docs/api.md "fleet".
json StoreJson(const StoreHealth& store) {
  return json{{"writable", store.writable},
              {"reason", store.reason},
              {"waiting_rows", store.waiting},
              {"failed_rows", store.failed},
              {"blocked_since_ms",
               store.blocked_since ? json(UnixMillis(*store.blocked_since)) : json(nullptr)}};
}

json PlacementJson(const PlacementInfo& p) {
  json starts = json::array();
  for (const Pose2& s : p.starts) {
    starts.push_back({RoundTo(s.x(), 1e-3), RoundTo(s.y(), 1e-3), RoundTo(s.theta(), 1e-3)});
  }
  return json{{"id", p.id},
              {"state", std::string(PlacementStateName(p.state))},
              {"x", p.request.point.x()},
              {"y", p.request.point.y()},
              {"theta", p.request.heading ? json(*p.request.heading) : json(nullptr)},
              {"message", p.message},
              {"starts", starts},
              {"requested_wall_ms", UnixMillis(p.requested)},
              {"answered_wall_ms", p.answered ? json(UnixMillis(*p.answered)) : json(nullptr)}};
}

json PlacementStateJson(const std::optional<PlacementInfo>& placement,
                        const Grid2D<uint8_t>* floor_plan) {
  json plan = nullptr;
  if (floor_plan != nullptr) {
    const MapLimits& l = floor_plan->limits();
    plan = {{"resolution", l.resolution()},
            {"origin", {l.origin().x(), l.origin().y()}},
            {"width", l.width()},
            {"height", l.height()},
            {"image", "/api/v1/floor_plan.png"}};
  }
  return json{{"placement", placement ? PlacementJson(*placement) : json(nullptr)},
              {"floor_plan", plan}};
}

json FleetJson(const FleetState& fleet) {
  json robots = json::array();
  for (const FleetRobot& robot : fleet.robots) robots.push_back(RobotJson(robot));
  return json{{"t", ToSeconds(fleet.t)},
              {"wall_ms", UnixMillis(fleet.wall)},
              {"mission", fleet.mission ? MissionJson(*fleet.mission) : json(nullptr)},
              {"robots", robots},
              {"dropped_samples", fleet.dropped_samples},
              {"store", StoreJson(fleet.store)},
              {"placement", fleet.placement ? PlacementJson(*fleet.placement) : json(nullptr)}};
}

std::string FleetMessage(const FleetState& fleet) {
  json message = FleetJson(fleet);
  message["type"] = "fleet";
  return DumpJson(message);
}

std::string HelloMessage(const SubscriptionState& state) {
  return DumpJson({{"type", "hello"},
                   {"mission", state.mission ? MissionJson(*state.mission) : json(nullptr)},
                   {"server_wall_ms", UnixMillis(state.wall)}});
}

std::string LiveMessageText(const LiveMessage& message) {
  return DumpJson(std::visit(MessageJson{}, message));
}

std::string TileFrame(int64_t mission, const std::vector<mapping::VersionedTile>& tiles) {
  return EncodeTileFrame(static_cast<uint32_t>(mission), tiles);
}

LiveSnapshot SnapshotOf(const SubscriptionState& state) {
  LiveSnapshot snapshot;
  if (state.mission) snapshot.mission = state.mission->id;
  snapshot.hello = HelloMessage(state);
  const int64_t frame_mission = state.mission ? state.mission->id : 0;
  for (const TileBatch& batch : state.tiles) {
    snapshot.tile_frames.push_back(TileFrame(frame_mission, batch));
  }
  if (state.fleet) snapshot.fleet = FleetMessage(*state.fleet);
  return snapshot;
}

}  // namespace cartomatic::gcs
