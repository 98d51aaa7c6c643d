#include "robot/slam/graph_slam_options_json.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace cartomatic::slam {
namespace {

using Field = std::variant<bool*, int*, double*>;

// The one table of (key -> field), used both to read and to write.
std::vector<std::pair<std::string, Field>> Fields(GraphSlamOptions& o) {
  mapping::LoopClosureOptions& c = o.closure;
  return {
      {"enabled", &o.loop_closure},
      {"rebuild_map", &o.rebuild_map},
      {"submap_keyframes", &c.submap_keyframes},
      {"resolution", &c.resolution},
      {"distance_radius", &c.distance_radius},
      {"min_score", &c.search.min_score},
      {"max_points", &c.search.max_points},
      {"angular_step", &c.search.angular_step},
      {"field_levels", &c.field.levels},
      {"max_point_range", &c.search.max_point_range},
      {"min_linear_window", &c.min_linear_window},
      {"linear_window_growth", &c.linear_window_growth},
      {"max_linear_window", &c.max_linear_window},
      {"min_angular_window", &c.min_angular_window},
      {"angular_window_growth", &c.angular_window_growth},
      {"max_angular_window", &c.max_angular_window},
      {"candidate_distance", &c.candidate_distance},
      {"min_sequence_gap", &c.min_sequence_gap},
      {"max_searches_per_keyframe", &c.max_searches_per_keyframe},
      {"search_every", &c.search_every},
      {"submap_free_space", &c.submap_free_space},
      {"submap_max_insert_range", &c.insertion.max_insert_range},
      {"submap_clear_range", &c.insertion.clear_range},
      {"max_refined_distance", &c.max_refined_distance},
      {"odometry_sigma_xy", &c.odometry_sigma_xy},
      {"odometry_sigma_theta", &c.odometry_sigma_theta},
      {"low_confidence_factor", &c.low_confidence_factor},
      {"closure_sigma_xy", &c.closure_sigma_xy},
      {"closure_sigma_theta", &c.closure_sigma_theta},
      {"max_closure_chi2", &c.max_closure_chi2},
      {"optimize_every", &c.optimize_every},
      {"solve_on_correction", &c.solve_on_correction},
      {"loss_scale", &c.solver.loss_scale},
      {"max_iterations", &c.solver.max_iterations},
      {"graduated", &c.solver.graduated},
      {"refinement.enabled", &o.refinement.enabled},
      {"refinement.keyframe_passes", &o.refinement.keyframe_passes},
      {"refinement.rebuild_final_map", &o.refinement.rebuild_final_map},
      {"refinement.icp_edges", &o.refinement.icp_edges},
      {"refinement.icp_edge_sigma_xy", &o.refinement.icp_edge_sigma_xy},
      {"refinement.icp_edge_sigma_theta", &o.refinement.icp_edge_sigma_theta},
      {"refinement.resolution", &o.refinement.map.resolution},
      {"refinement.normal_neighbors", &o.refinement.map.normal_neighbors},
      {"refinement.normal_radius", &o.refinement.map.normal_radius},
      {"refinement.max_normal_flatness", &o.refinement.map.max_normal_flatness},
      {"refinement.min_coherence", &o.refinement.map.min_coherence},
      {"refinement.max_iterations", &o.refinement.icp.max_iterations},
      {"refinement.max_correspondence", &o.refinement.icp.max_correspondence},
      {"refinement.cauchy_scale", &o.refinement.icp.cauchy_scale},
      {"refinement.max_points", &o.refinement.icp.max_points},
      {"refinement.min_correspondences", &o.refinement.icp.min_correspondences},
      {"refinement.max_translation", &o.refinement.icp.max_translation},
      {"refinement.max_rotation", &o.refinement.icp.max_rotation},
      {"refinement.damping", &o.refinement.icp.damping},
  };
}

Status Read(const nlohmann::json& v, const std::string& path, const Field& field) {
  if (bool* const* b = std::get_if<bool*>(&field)) {
    if (!v.is_boolean()) return InvalidArgumentError(path + ": expected true or false");
    **b = v.get<bool>();
  } else if (int* const* i = std::get_if<int*>(&field)) {
    if (!v.is_number_integer()) return InvalidArgumentError(path + ": expected an integer");
    // Checked before the narrowing get<int>(): 4294967298 would wrap to 2.
    if (v.is_number_unsigned() ? v.get<uint64_t>() > static_cast<uint64_t>(INT32_MAX)
                               : v.get<int64_t>() < INT32_MIN || v.get<int64_t>() > INT32_MAX) {
      return InvalidArgumentError(path + ": " + v.dump() + " is beyond a 32-bit integer");
    }
    **i = v.get<int>();
  } else {
    if (!v.is_number()) return InvalidArgumentError(path + ": expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) return InvalidArgumentError(path + ": not finite");
    *std::get<double*>(field) = d;
  }
  return Status::Ok();
}

}  // namespace

Result<GraphSlamOptions> ParseGraphSlamOptions(const nlohmann::json& j,
                                               const GraphSlamOptions& defaults) {
  GraphSlamOptions o = defaults;
  if (!j.is_object()) return InvalidArgumentError("loop_closure: expected an object");
  const auto fields = Fields(o);
  for (const auto& [key, value] : j.items()) {
    const std::string path = "loop_closure." + key;
    bool known = false;
    for (const auto& [name, field] : fields) {
      if (name != key) continue;
      known = true;
      CARTO_RETURN_IF_ERROR(Read(value, path, field));
    }
    if (!known) return InvalidArgumentError(path + ": unknown option");
  }
  CARTO_RETURN_IF_ERROR(mapping::ValidateLoopClosureOptions(o.closure));
  CARTO_RETURN_IF_ERROR(ValidateScanRefinementOptions(o.refinement));
  return o;
}

nlohmann::json GraphSlamOptionsToJson(const GraphSlamOptions& options) {
  GraphSlamOptions copy = options;
  nlohmann::json j = nlohmann::json::object();
  for (const auto& entry : Fields(copy)) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one.
    const auto& name = entry.first;
    std::visit([&j, &name](auto* p) { j[name] = *p; }, entry.second);
  }
  return j;
}

}  // namespace cartomatic::slam
