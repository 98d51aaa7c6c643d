#include "robot/node/robot_node_options_json.h"

#include <cmath>
#include <cstdint>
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
    // Checked before the narrowing get<int>(): 4294967298 would wrap to 2.
    if (v.is_number_unsigned() ? v.get<uint64_t>() > static_cast<uint64_t>(INT32_MAX)
                               : v.get<int64_t>() < INT32_MIN || v.get<int64_t>() > INT32_MAX) {
      return InvalidArgumentError(path + ": " + v.dump() + " is beyond a 32-bit integer");
    }
    *field = v.get<int>();
    return Status::Ok();
  };
}

Reader Boolean(bool* field) {
  return [field](const nlohmann::json& v, const std::string& path) -> Status {
    if (!v.is_boolean()) return InvalidArgumentError(path + ": expected true or false");
    *field = v.get<bool>();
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
  LocalisationMonitorOptions& m = o.localisation;
  RelocaliserOptions& r = o.relocalisation;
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
      {"localisation", Object({{"near_distance", Number(&m.near_distance)},
                               {"min_points", Integer(&m.min_points)},
                               {"good_score", Number(&m.good_score)},
                               {"good_near_fraction", Number(&m.good_near_fraction)},
                               {"bad_near_fraction", Number(&m.bad_near_fraction)},
                               {"bad_odometry_offset", Number(&m.bad_odometry_offset)},
                               {"bad_odometry_turn", Number(&m.bad_odometry_turn)},
                               {"min_translation_slope", Number(&m.min_translation_slope)},
                               {"degraded_after", Integer(&m.degraded_after)},
                               {"lost_after", Integer(&m.lost_after)},
                               {"recover_after", Integer(&m.recover_after)},
                               {"max_weak_slide", Number(&m.max_weak_slide)},
                               {"jump_window", Number(&m.jump_window)},
                               {"max_jump", Number(&m.max_jump)},
                               {"quality_alpha", Number(&m.quality_alpha)}})},
      {"relocalisation", Object({{"initial_window", Number(&r.initial_window)},
                                 {"window_growth", Number(&r.window_growth)},
                                 {"max_window", Number(&r.max_window)},
                                 {"theta_step", Number(&r.theta_step)},
                                 {"search_points", Integer(&r.search_points)},
                                 {"min_search_score", Number(&r.min_search_score)},
                                 {"attempt_period", Number(&r.attempt_period)},
                                 {"accept_score", Number(&r.accept_score)},
                                 {"accept_near_fraction", Number(&r.accept_near_fraction)},
                                 {"min_known_points", Integer(&r.min_known_points)},
                                 {"accept_near_all", Number(&r.accept_near_all)},
                                 {"confirm_scans", Integer(&r.confirm_scans)},
                                 {"ambiguity_margin", Number(&r.ambiguity_margin)},
                                 {"distinct_linear", Number(&r.distinct_linear)},
                                 {"distinct_angular", Number(&r.distinct_angular)},
                                 {"max_time_lost", Number(&r.max_time_lost)}})},
      {"share_level", Integer(&o.broadcast.share_level)},
      {"exploration", Object({{"occupied_percent", Integer(&o.map.occupied_percent)},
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
      {"keep_clear_path", Boolean(&o.mission.keep_clear_path)},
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
      {"peer_standing_time", Number(&o.peers.standing_time)},
      {"max_hold", Number(&o.mission.max_hold)},
      {"blocked_timeout", Number(&o.recovery.blocked_timeout)},
      {"recovery_speed", Number(&o.recovery.speed)},
      {"recovery_time", Number(&o.recovery.duration)},
      {"stale_timeout", Number(&o.mission.stale_timeout)},
      {"growth_area", Number(&o.mission.growth_area)},
      {"growth_fraction", Number(&o.mission.growth_fraction)},
      {"default_time_limit", Seconds(&o.mission.default_time_limit)},
      // RGB-D keyframes (issue 14 §4).
      {"rgbd_keyframes",
       Object({{"enabled", Boolean(&o.rgbd_keyframes.enabled)},
               {"min_translation", Number(&o.rgbd_keyframes.min_translation)},
               {"min_rotation", Number(&o.rgbd_keyframes.min_rotation)},
               {"min_period", Number(&o.rgbd_keyframes.min_period)},
               {"max_turn_rate", Number(&o.rgbd_keyframes.max_turn_rate)},
               {"fast_turn_rotation", Number(&o.rgbd_keyframes.fast_turn_rotation)},
               {"max_width", Integer(&o.rgbd_keyframes.max_width)}})},
      // Issue 14 §3: RGB-D on and the calibration phase (docs/node.md).
      {"rgbd", Boolean(&o.rgbd)},
      {"calibration", Object({{"enabled", Boolean(&o.calibration.enabled)},
                              {"views", Integer(&o.calibration.views)},
                              {"budget", Seconds(&o.calibration.budget)},
                              {"turn_rate", Number(&o.calibration.turn_rate)},
                              {"settle", Seconds(&o.calibration.settle)}})},
      // Issue 16: object detection on the RGB-D keyframes (docs/objects.md).
      {"objects",
       Object({{"min_objectness", Number(&o.objects.min_objectness)},
               {"max_per_frame", Integer(&o.objects.max_per_frame)},
               {"send_crops", Boolean(&o.objects.send_crops)},
               {"lidar_veto_beams", Integer(&o.objects.lidar_veto_beams)},
               {"lidar_wall_length", Number(&o.objects.lidar_wall_length)},
               {"min_seen_share", Number(&o.objects.min_seen_share)},
               {"lidar_wall_refit", Boolean(&o.objects.lidar_wall_refit)},
               {"min_image_side", Integer(&o.objects.min_image_side)},
               {"min_pixel_share", Number(&o.objects.min_pixel_share)},
               {"walls_occlude", Boolean(&o.objects.detection.walls_occlude)},
               {"face_aligned_footprint", Boolean(&o.objects.detection.face_aligned_footprint)},
               {"size_test", Boolean(&o.objects.classify.size_test)},
               {"complete_towards_cut", Boolean(&o.objects.classify.complete_towards_cut)},
               {"resolve_side_ties", Boolean(&o.objects.classify.resolve_side_ties)}})},
      // Issue 14 §4: the end-of-run upload of full-resolution RGB-D keyframes.
      {"rgbd_journal", Object({{"enabled", Boolean(&o.rgbd_journal.enabled)},
                               {"upload_bytes_per_s", Number(&o.rgbd_journal.upload_bytes_per_s)},
                               {"burst_bytes", Number(&o.rgbd_journal.burst_bytes)}})},
  };
  CARTO_RETURN_IF_ERROR(ReadObject(j, "", top));
  CARTO_RETURN_IF_ERROR(ValidateRobotNodeOptions(o));
  return o;
}

}  // namespace cartomatic::node
