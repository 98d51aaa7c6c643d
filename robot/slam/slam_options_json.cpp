#include "robot/slam/slam_options_json.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <string>

namespace cartomatic::slam {
namespace {

// One table of (key -> field) per struct, used both to read and to write.
using Readers = std::map<std::string, std::function<Status(const nlohmann::json&)>>;

template <typename T>
std::function<Status(const nlohmann::json&)> Field(T* field, std::string path) {
  return [field, path](const nlohmann::json& v) -> Status {
    if constexpr (std::is_same_v<T, bool>) {
      if (!v.is_boolean()) return InvalidArgumentError(path + ": expected true or false");
      *field = v.get<bool>();
    } else if constexpr (std::is_same_v<T, int>) {
      if (!v.is_number_integer()) return InvalidArgumentError(path + ": expected an integer");
      // Checked before the narrowing get<int>(): 4294967298 would wrap to 2.
      if (v.is_number_unsigned() ? v.get<uint64_t>() > static_cast<uint64_t>(INT32_MAX)
                                 : v.get<int64_t>() < INT32_MIN || v.get<int64_t>() > INT32_MAX) {
        return InvalidArgumentError(path + ": " + v.dump() + " is beyond a 32-bit integer");
      }
      *field = v.get<int>();
    } else {
      if (!v.is_number()) return InvalidArgumentError(path + ": expected a number");
      *field = v.get<double>();
      if (!std::isfinite(*field)) return InvalidArgumentError(path + ": not finite");
    }
    return Status::Ok();
  };
}

Status ReadObject(const nlohmann::json& j, const std::string& where, const Readers& readers) {
  if (!j.is_object()) return InvalidArgumentError(where + ": expected an object");
  for (const auto& [key, value] : j.items()) {
    const std::string path = where.empty() ? key : where + "." + key;
    auto it = readers.find(key);
    if (it == readers.end()) return InvalidArgumentError(path + ": unknown option");
    CARTO_RETURN_IF_ERROR(it->second(value));
  }
  return Status::Ok();
}

Readers NelderMeadReaders(mapping::NelderMeadOptions& o, const std::string& w) {
  return {{"reflection", Field(&o.reflection, w + ".reflection")},
          {"expansion", Field(&o.expansion, w + ".expansion")},
          {"contraction", Field(&o.contraction, w + ".contraction")},
          {"shrink", Field(&o.shrink, w + ".shrink")},
          {"max_iterations", Field(&o.max_iterations, w + ".max_iterations")},
          {"value_tolerance", Field(&o.value_tolerance, w + ".value_tolerance")},
          {"size_tolerance_ratio", Field(&o.size_tolerance_ratio, w + ".size_tolerance_ratio")}};
}

}  // namespace

Result<SlamOptions> ParseSlamOptions(const nlohmann::json& j, const SlamOptions& defaults) {
  SlamOptions o = defaults;
  mapping::ScanMatcherOptions& m = o.matcher;
  const Readers nm = NelderMeadReaders(m.nelder_mead, "matcher.nelder_mead");
  const Readers matcher = {
      {"truncation", Field(&m.truncation, "matcher.truncation")},
      {"initial_step_xy", Field(&m.initial_step_xy, "matcher.initial_step_xy")},
      {"initial_step_theta", Field(&m.initial_step_theta, "matcher.initial_step_theta")},
      {"restarts", Field(&m.restarts, "matcher.restarts")},
      {"coarse_max_points", Field(&m.coarse_max_points, "matcher.coarse_max_points")},
      {"heading_seeds", Field(&m.heading_seeds, "matcher.heading_seeds")},
      {"seed_score_threshold", Field(&m.seed_score_threshold, "matcher.seed_score_threshold")},
      {"heading_seed_step", Field(&m.heading_seed_step, "matcher.heading_seed_step")},
      {"probe_step", Field(&m.probe_step, "matcher.probe_step")},
      {"probe_step_theta", Field(&m.probe_step_theta, "matcher.probe_step_theta")},
      {"min_translation_slope", Field(&m.min_translation_slope, "matcher.min_translation_slope")},
      {"nelder_mead",
       [&](const nlohmann::json& v) { return ReadObject(v, "matcher.nelder_mead", nm); }},
  };
  RecoveryOptions& r = o.recovery;
  const Readers search = {
      {"max_point_range", Field(&r.search.max_point_range, "recovery.search.max_point_range")},
      {"max_points", Field(&r.search.max_points, "recovery.search.max_points")},
      {"min_score", Field(&r.search.min_score, "recovery.search.min_score")},
      {"angular_step", Field(&r.search.angular_step, "recovery.search.angular_step")},
  };
  const Readers field = {
      {"sigma", Field(&r.field.sigma, "recovery.field.sigma")},
      {"radius", Field(&r.field.radius, "recovery.field.radius")},
      {"levels", Field(&r.field.levels, "recovery.field.levels")},
      {"unknown_value", Field(&r.field.unknown_value, "recovery.field.unknown_value")},
  };
  const Readers recovery = {
      {"enabled", Field(&r.enabled, "recovery.enabled")},
      {"max_prediction_gap", Field(&r.max_prediction_gap, "recovery.max_prediction_gap")},
      {"trigger_score", Field(&r.trigger_score, "recovery.trigger_score")},
      {"on_low_confidence", Field(&r.on_low_confidence, "recovery.on_low_confidence")},
      {"max_speed", Field(&r.max_speed, "recovery.max_speed")},
      {"max_turn_rate", Field(&r.max_turn_rate, "recovery.max_turn_rate")},
      {"min_linear_window", Field(&r.min_linear_window, "recovery.min_linear_window")},
      {"max_linear_window", Field(&r.max_linear_window, "recovery.max_linear_window")},
      {"min_angular_window", Field(&r.min_angular_window, "recovery.min_angular_window")},
      {"max_angular_window", Field(&r.max_angular_window, "recovery.max_angular_window")},
      {"min_field_gain", Field(&r.min_field_gain, "recovery.min_field_gain")},
      {"prior_translation_weight",
       Field(&r.prior_translation_weight, "recovery.prior_translation_weight")},
      {"prior_rotation_weight", Field(&r.prior_rotation_weight, "recovery.prior_rotation_weight")},
      {"angular_step_range", Field(&r.angular_step_range, "recovery.angular_step_range")},
      {"search", [&](const nlohmann::json& v) { return ReadObject(v, "recovery.search", search); }},
      {"field", [&](const nlohmann::json& v) { return ReadObject(v, "recovery.field", field); }},
  };
  OccupancyGridOptions& g = o.occupancy;
  const Readers occupancy = {
      {"hit_probability", Field(&g.hit_probability, "occupancy.hit_probability")},
      {"miss_probability", Field(&g.miss_probability, "occupancy.miss_probability")},
      {"min_log_odds", Field(&g.min_log_odds, "occupancy.min_log_odds")},
      {"max_log_odds", Field(&g.max_log_odds, "occupancy.max_log_odds")},
  };
  mapping::ScanInsertionOptions& in = o.insertion;  // Its keys sit at the top level.
  const Readers top = {
      {"resolution", Field(&o.resolution, "resolution")},
      {"distance_radius", Field(&o.distance_radius, "distance_radius")},
      {"clear_range", Field(&in.clear_range, "clear_range")},
      {"max_insert_range", Field(&in.max_insert_range, "max_insert_range")},
      {"min_point_spacing", Field(&o.min_point_spacing, "min_point_spacing")},
      {"keyframe_distance", Field(&o.keyframe_distance, "keyframe_distance")},
      {"keyframe_angle", Field(&o.keyframe_angle, "keyframe_angle")},
      {"keyframe_interval", Field(&o.keyframe_interval, "keyframe_interval")},
      {"hold_weak_axis", Field(&o.hold_weak_axis, "hold_weak_axis")},
      {"sub_cell_points", Field(&o.sub_cell_points, "sub_cell_points")},
      {"sub_cell_min_hits", Field(&o.sub_cell_min_hits, "sub_cell_min_hits")},
      {"grow_margin", Field(&in.grow_margin, "grow_margin")},
      {"hit_free_gap", Field(&in.hit_free_gap, "hit_free_gap")},
      {"grazing_free_cells", Field(&in.grazing_free_cells, "grazing_free_cells")},
      {"max_free_gap", Field(&in.max_free_gap, "max_free_gap")},
      {"max_free_range", Field(&in.max_free_range, "max_free_range")},
      {"max_hit_range", Field(&in.max_hit_range, "max_hit_range")},
      {"max_match_range", Field(&o.max_match_range, "max_match_range")},
      {"open_space_points", Field(&o.open_space_points, "open_space_points")},
      {"open_space_spacing", Field(&o.open_space_spacing, "open_space_spacing")},
      {"max_odometry_speed", Field(&o.max_odometry_speed, "max_odometry_speed")},
      {"max_odometry_turn_rate", Field(&o.max_odometry_turn_rate, "max_odometry_turn_rate")},
      {"matcher", [&](const nlohmann::json& v) { return ReadObject(v, "matcher", matcher); }},
      {"occupancy", [&](const nlohmann::json& v) { return ReadObject(v, "occupancy", occupancy); }},
      {"recovery", [&](const nlohmann::json& v) { return ReadObject(v, "recovery", recovery); }},
  };
  CARTO_RETURN_IF_ERROR(ReadObject(j, "", top));
  // Ranges the algorithms rely on.
  if (!(o.resolution > 0.0)) return InvalidArgumentError("resolution: must be > 0");
  if (o.open_space_points < 0) return InvalidArgumentError("open_space_points: must be >= 0");
  if (!(o.open_space_spacing >= 0.0)) {
    return InvalidArgumentError("open_space_spacing: must be >= 0");
  }
  if (o.sub_cell_min_hits < 2) return InvalidArgumentError("sub_cell_min_hits: must be >= 2");
  if (o.distance_radius < o.resolution) {
    return InvalidArgumentError("distance_radius: must be at least one cell (resolution)");
  }
  if (in.hit_free_gap < 0.0 || in.grazing_free_cells < 0.0 || in.max_free_gap < 0.0) {
    return InvalidArgumentError("hit_free_gap, grazing_free_cells, max_free_gap: must be >= 0");
  }
  if (!(g.hit_probability > 0.5 && g.hit_probability < 1.0)) {
    return InvalidArgumentError("occupancy.hit_probability: must be in (0.5, 1)");
  }
  if (!(g.miss_probability > 0.0 && g.miss_probability < 0.5)) {
    return InvalidArgumentError("occupancy.miss_probability: must be in (0, 0.5)");
  }
  if (!(g.min_log_odds < 0.0 && g.max_log_odds > 0.0)) {
    return InvalidArgumentError("occupancy: need min_log_odds < 0 < max_log_odds");
  }
  if (m.coarse_max_points < 0) {
    return InvalidArgumentError("matcher.coarse_max_points: must be >= 0");
  }
  if (m.restarts < 0 || m.nelder_mead.max_iterations < 1) {
    return InvalidArgumentError("matcher: restarts >= 0 and nelder_mead.max_iterations >= 1");
  }
  if (!(r.min_linear_window >= 0.0 && r.max_linear_window >= r.min_linear_window &&
        r.min_angular_window >= 0.0 && r.max_angular_window >= r.min_angular_window &&
        r.max_angular_window <= std::numbers::pi)) {
    return InvalidArgumentError(
        "recovery: need 0 <= min_linear_window <= max_linear_window and 0 <= "
        "min_angular_window <= max_angular_window <= pi");
  }
  if (!(r.max_speed >= 0.0 && r.max_turn_rate >= 0.0 && r.max_prediction_gap >= 0.0)) {
    return InvalidArgumentError(
        "recovery: max_speed, max_turn_rate and max_prediction_gap must be >= 0");
  }
  if (!(r.prior_translation_weight >= 0.0 && r.prior_rotation_weight >= 0.0 &&
        r.angular_step_range >= 0.0 && std::isfinite(r.prior_translation_weight) &&
        std::isfinite(r.prior_rotation_weight) && std::isfinite(r.angular_step_range))) {
    return InvalidArgumentError(
        "recovery: prior_translation_weight, prior_rotation_weight and angular_step_range must "
        "be finite and >= 0");
  }
  if (Status s = mapping::ValidateSearchFieldOptions(r.field); !s.ok()) {
    return s.WithContext("recovery.field");
  }
  if (r.field.radius > o.distance_radius) {
    return InvalidArgumentError("recovery.field.radius: must be at most distance_radius");
  }
  if (Status s = mapping::ValidateSearchOptions(r.search); !s.ok()) {
    return s.WithContext("recovery.search");
  }
  if (!(m.initial_step_xy > 0.0 && m.initial_step_theta > 0.0)) {
    return InvalidArgumentError("matcher: initial steps must be > 0");
  }
  return o;
}

nlohmann::json SlamOptionsToJson(const SlamOptions& o) {
  const mapping::NelderMeadOptions& n = o.matcher.nelder_mead;
  return {
      {"resolution", o.resolution},
      {"distance_radius", o.distance_radius},
      {"clear_range", o.insertion.clear_range},
      {"max_insert_range", o.insertion.max_insert_range},
      {"min_point_spacing", o.min_point_spacing},
      {"keyframe_distance", o.keyframe_distance},
      {"keyframe_angle", o.keyframe_angle},
      {"keyframe_interval", o.keyframe_interval},
      {"hold_weak_axis", o.hold_weak_axis},
      {"sub_cell_points", o.sub_cell_points},
      {"sub_cell_min_hits", o.sub_cell_min_hits},
      {"grow_margin", o.insertion.grow_margin},
      {"hit_free_gap", o.insertion.hit_free_gap},
      {"grazing_free_cells", o.insertion.grazing_free_cells},
      {"max_free_gap", o.insertion.max_free_gap},
      {"max_free_range", o.insertion.max_free_range},
      {"max_hit_range", o.insertion.max_hit_range},
      {"max_match_range", o.max_match_range},
      {"open_space_points", o.open_space_points},
      {"open_space_spacing", o.open_space_spacing},
      {"max_odometry_speed", o.max_odometry_speed},
      {"max_odometry_turn_rate", o.max_odometry_turn_rate},
      {"recovery",
       {{"enabled", o.recovery.enabled},
        {"max_prediction_gap", o.recovery.max_prediction_gap},
        {"trigger_score", o.recovery.trigger_score},
        {"on_low_confidence", o.recovery.on_low_confidence},
        {"max_speed", o.recovery.max_speed},
        {"max_turn_rate", o.recovery.max_turn_rate},
        {"min_linear_window", o.recovery.min_linear_window},
        {"max_linear_window", o.recovery.max_linear_window},
        {"min_angular_window", o.recovery.min_angular_window},
        {"max_angular_window", o.recovery.max_angular_window},
        {"min_field_gain", o.recovery.min_field_gain},
        {"prior_translation_weight", o.recovery.prior_translation_weight},
        {"prior_rotation_weight", o.recovery.prior_rotation_weight},
        {"angular_step_range", o.recovery.angular_step_range},
        {"search",
         {{"max_point_range", o.recovery.search.max_point_range},
          {"max_points", o.recovery.search.max_points},
          {"min_score", o.recovery.search.min_score},
          {"angular_step", o.recovery.search.angular_step}}},
        {"field",
         {{"sigma", o.recovery.field.sigma},
          {"radius", o.recovery.field.radius},
          {"levels", o.recovery.field.levels},
          {"unknown_value", o.recovery.field.unknown_value}}}}},
      {"occupancy",
       {{"hit_probability", o.occupancy.hit_probability},
        {"miss_probability", o.occupancy.miss_probability},
        {"min_log_odds", o.occupancy.min_log_odds},
        {"max_log_odds", o.occupancy.max_log_odds}}},
      {"matcher",
       {{"truncation", o.matcher.truncation},
        {"initial_step_xy", o.matcher.initial_step_xy},
        {"initial_step_theta", o.matcher.initial_step_theta},
        {"restarts", o.matcher.restarts},
        {"coarse_max_points", o.matcher.coarse_max_points},
        {"heading_seeds", o.matcher.heading_seeds},
        {"seed_score_threshold", o.matcher.seed_score_threshold},
        {"heading_seed_step", o.matcher.heading_seed_step},
        {"probe_step", o.matcher.probe_step},
        {"probe_step_theta", o.matcher.probe_step_theta},
        {"min_translation_slope", o.matcher.min_translation_slope},
        {"nelder_mead",
         {{"reflection", n.reflection},
          {"expansion", n.expansion},
          {"contraction", n.contraction},
          {"shrink", n.shrink},
          {"max_iterations", n.max_iterations},
          {"value_tolerance", n.value_tolerance},
          {"size_tolerance_ratio", n.size_tolerance_ratio}}}}},
  };
}

}  // namespace cartomatic::slam
