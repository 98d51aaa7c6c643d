#include "shared/mapping/fleet_graph_map.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/mapping/scan_points.h"

namespace cartomatic::mapping {

LoopClosureOptions FleetGraphMapOptions::StationLoopClosureOptions() {
  LoopClosureOptions o;
  o.anchor_trajectories = true;
  // The robots' keyframes are ~0.5 m apart: a submap of 10 spans ~5 m.
  o.submap_keyframes = 10;
  // Five robots revisit each other's corridors all the time (hospital: ~1700
  // closures for 2571 keyframes): a solve every 40 closures, not 5, keeps the
  // solver at ~40 solves per mission (gcs_map_bench, docs/benchmarks.md).
  o.optimize_every = 40;
  // Sparse keyframes from several robots: every one is searched (the dense
  // single-log default samples every 2nd).
  o.search_every = 1;
  return o;
}

Status ValidateFleetGraphMapOptions(const FleetGraphMapOptions& options) {
  if (!options.closure.anchor_trajectories) {
    return InvalidArgumentError(
        "fleet_graph.closure.anchor_trajectories: must be set (robots start at known poses)");
  }
  if (!(options.point_spacing >= 0.0) || !std::isfinite(options.point_spacing)) {
    return InvalidArgumentError("fleet_graph.point_spacing: must be >= 0");
  }
  if (!(options.max_point_range > 0.0)) {
    return InvalidArgumentError("fleet_graph.max_point_range: must be > 0");
  }
  if (!(options.map.resolution > 0.0) || !std::isfinite(options.map.resolution)) {
    return InvalidArgumentError("fleet_graph.map.resolution: must be > 0");
  }
  return ValidateLoopClosureOptions(options.closure).WithContext("fleet_graph");
}

FleetGraphMap::FleetGraphMap(const FleetGraphMapOptions& options)
    : options_(options), closure_(options.closure) {}

Result<bool> FleetGraphMap::Add(int robot, const Keyframe& keyframe) {
  CARTO_RETURN_IF_ERROR(ValidateKeyframe(keyframe, options_.map));
  LoopClosureKeyframe k;
  k.trajectory = robot;
  k.sequence = keyframe.seq;
  k.stamp = keyframe.stamp;
  k.pose = keyframe.pose;
  k.sensor_in_robot = keyframe.sensor_in_robot;
  k.scan = keyframe.scan;
  k.points = ScanEndPoints(keyframe.scan, keyframe.sensor_in_robot, options_.max_point_range,
                           options_.point_spacing);
  Result<bool> solved = closure_.AddKeyframe(k);
  if (!solved.ok()) return solved.status().WithContext("robot " + std::to_string(robot));
  nodes_[robot][keyframe.seq] = closure_.num_keyframes() - 1;
  newest_t_ = std::max(newest_t_, ToSeconds(keyframe.stamp));
  if (*solved) Solved();
  return *solved;
}

PoseGraphSummary FleetGraphMap::Optimize() {
  if (closure_.num_keyframes() == 0) return {};
  const PoseGraphSummary summary = closure_.Optimize();
  Solved();
  return summary;
}

void FleetGraphMap::Solved() {
  // LoopClosure times its solves (the residual checks included): its last
  // one is the difference of the totals.
  const LoopClosureStats& s = closure_.stats();
  const double total_ms = 1e3 * s.solve_seconds;
  stats_.last_solve_ms = total_ms - stats_.total_solve_ms;
  stats_.total_solve_ms = total_ms;
  stats_.max_solve_ms = 1e3 * s.max_solve_seconds;
  stats_.last_optimized_t = newest_t_;
}

Pose2 FleetGraphMap::Corrected(int robot, const Keyframe& keyframe) const {
  const auto r = nodes_.find(robot);
  if (r == nodes_.end() || r->second.empty()) return keyframe.pose;
  auto it = r->second.upper_bound(keyframe.seq);
  if (it != r->second.begin()) --it;  // The nearest at or before, else the first after.
  const int n = it->second;
  return closure_.pose(n) * Between(closure_.keyframe(n).pose, keyframe.pose);
}

std::vector<OptimizedPose> FleetGraphMap::Trajectories() const {
  std::vector<OptimizedPose> out;
  out.reserve(closure_.num_keyframes());
  for (const auto& [robot, nodes] : nodes_) {
    for (const auto& [seq, n] : nodes) {
      const LoopClosureKeyframe& k = closure_.keyframe(n);
      out.push_back({robot, seq, k.stamp, k.pose, closure_.pose(n)});
    }
  }
  return out;
}

GlobalMap FleetGraphMap::BuildMap() const {
  GlobalMap map(options_.map);
  for (int n = 0; n < closure_.num_keyframes(); ++n) {
    const LoopClosureKeyframe& k = closure_.keyframe(n);
    Keyframe at;
    at.seq = static_cast<uint32_t>(k.sequence);
    at.stamp = k.stamp;
    at.pose = closure_.pose(n);
    at.sensor_in_robot = k.sensor_in_robot;
    at.scan = k.scan;
    // Validated when added; an optimised pose stays finite.
    (void)map.Insert(at, ToSeconds(k.stamp));
  }
  return map;
}

FleetGraphStats FleetGraphMap::stats() const {
  FleetGraphStats s = stats_;
  const LoopClosureStats& c = closure_.stats();
  s.keyframes = closure_.num_keyframes();
  s.robots = static_cast<int>(nodes_.size());
  s.nodes = closure_.graph().num_nodes();
  s.edges = static_cast<int>(closure_.graph().edges().size());
  s.closures = 0;
  s.inter_robot_closures = 0;
  for (const PoseGraphEdge& e : closure_.graph().edges()) {
    s.closures += e.kind != EdgeKind::kOdometry;
    s.inter_robot_closures += e.kind == EdgeKind::kInterRobot;
  }
  s.rejected = c.rejected_score + c.rejected_residual;
  s.optimizations = c.optimizations;
  s.search_s = c.search_seconds;
  s.built_submap_bytes = c.built_submap_bytes;
  s.peak_built_submap_bytes = c.peak_built_submap_bytes;
  s.submap_releases = c.submap_releases;
  return s;
}

}  // namespace cartomatic::mapping
