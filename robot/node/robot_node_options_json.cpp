#include "robot/node/robot_node_options_json.h"

#include <cmath>
#include <functional>
#include <map>
#include <string>

#include "robot/slam/slam_options_json.h"

namespace cartomatic::node {
namespace {

using Reader = std::function<Status(const nlohmann::json&, const std::string& path)>;
using Readers = std::map<std::string, Reader>;

Reader Number(double* field) {
  return [field](const nlohmann::json& v, const std::string& path) -> Status {
    if (!v.is_number()) return InvalidArgumentError(path + ": expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) return InvalidArgumentError(path + ": not finite");
    *field = d;
    return Status::Ok();
  };
}

Reader Integer(int* field) {
  return [field](const nlohmann::json& v, const std::string& path) -> Status {
    if (!v.is_number_integer()) return InvalidArgumentError(path + ": expected an integer");
    *field = v.get<int>();
    return Status::Ok();
  };
}

Reader Seconds(Duration* field) {
  return [field](const nlohmann::json& v, const std::string& path) -> Status {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      return InvalidArgumentError(path + ": expected a number of seconds");
    }
    *field = FromSeconds(v.get<double>());
    return Status::Ok();
  };
}

Status ReadObject(const nlohmann::json& j, const std::string& where, const Readers& readers) {
  if (!j.is_object()) {
    return InvalidArgumentError((where.empty() ? "config" : where) + ": expected an object");
  }
  for (const auto& [key, value] : j.items()) {
    const std::string path = where.empty() ? key : where + "." + key;
    auto it = readers.find(key);
    if (it == readers.end()) return InvalidArgumentError(path + ": unknown option");
    CARTO_RETURN_IF_ERROR(it->second(value, path));
  }
  return Status::Ok();
}

Reader Object(Readers readers) {
  return [readers = std::move(readers)](const nlohmann::json& v, const std::string& path) {
    return ReadObject(v, path, readers);
  };
}

}  // namespace

Result<RobotNodeOptions> ParseRobotNodeOptions(const nlohmann::json& j,
                                               const RobotNodeOptions& defaults) {
  RobotNodeOptions o = defaults;
  planning::LatticePlannerOptions& p = o.planner;
  control::TrajectoryFollowerOptions& f = o.follower;
  const Readers top = {
      {"slam",
       [&](const nlohmann::json& v, const std::string& path) -> Status {
         Result<slam::SlamOptions> slam = slam::ParseSlamOptions(v, o.slam);
         if (!slam.ok()) return InvalidArgumentError(path + "." + slam.status().message());
         o.slam = *slam;
         return Status::Ok();
       }},
      {"strategy",
       [&](const nlohmann::json& v, const std::string& path) -> Status {
         if (!v.is_string()) return InvalidArgumentError(path + ": expected a string");
         o.strategy = v.get<std::string>();
         return Status::Ok();
       }},
      {"prediction",
       [&](const nlohmann::json& v, const std::string& path) -> Status {
         if (!v.is_string()) return InvalidArgumentError(path + ": expected a string");
         o.prediction = v.get<std::string>();
         return Status::Ok();
       }},
      {"odometry", Object({{"track_separation", Number(&o.odometry.track_separation)}})},
      {"share_level", Integer(&o.broadcast.share_level)},
      {"exploration", Object({{"occupied_percent", Integer(&o.map.occupied_percent)},
                              {"robot_radius", Number(&o.map.robot_radius)},
                              {"min_frontier_size", Number(&o.targets.frontiers.min_size)}})},
      {"blacklist", Object({{"duration", Seconds(&o.blacklist.duration)},
                            {"radius", Number(&o.blacklist.radius)}})},
      {"planner", Object({{"inflation_radius", Number(&p.inflation_radius)},
                          {"penalty_weight", Number(&p.penalty_weight)},
                          {"penalty_distance", Number(&p.penalty_distance)},
                          {"heuristic_weight", Number(&p.heuristic_weight)},
                          {"resolution", Number(&p.lattice.resolution)}})},
      {"follower", Object({{"max_track_speed", Number(&f.max_track_speed)},
                           {"lookahead", Number(&f.lookahead)},
                           {"goal_tolerance", Number(&f.goal_tolerance)},
                           {"stop_clearance", Number(&f.stop_clearance)},
                           {"max_turn_rate", Number(&f.max_turn_rate)},
                           {"turn_gain", Number(&f.turn_gain)}})},
      {"replan_period", Number(&o.mission.replan_period)},
      {"reselect_period", Number(&o.mission.reselect_period)},
      {"tile_period", Number(&o.broadcast.tile_period)},
      {"progress_timeout", Number(&o.mission.progress_timeout)},
      {"progress_distance", Number(&o.mission.progress_distance)},
      {"max_failures", Integer(&o.mission.max_failures)},
      {"no_frontier_grace", Number(&o.mission.no_frontier_grace)},
      {"home_tolerance", Number(&o.mission.home_tolerance)},
      {"battery_return_soc", Number(&o.mission.battery_return_soc)},
      {"return_speed", Number(&o.mission.return_speed)},
      {"return_margin", Number(&o.mission.return_margin)},
      {"peer_timeout", Number(&o.peers.timeout)},
      {"blocked_timeout", Number(&o.recovery.blocked_timeout)},
      {"recovery_speed", Number(&o.recovery.speed)},
      {"recovery_time", Number(&o.recovery.duration)},
      {"stale_timeout", Number(&o.mission.stale_timeout)},
      {"growth_area", Number(&o.mission.growth_area)},
      {"growth_fraction", Number(&o.mission.growth_fraction)},
      {"default_time_limit", Seconds(&o.mission.default_time_limit)},
  };
  CARTO_RETURN_IF_ERROR(ReadObject(j, "", top));
  CARTO_RETURN_IF_ERROR(ValidateRobotNodeOptions(o));
  return o;
}

}  // namespace cartomatic::node
