#include "shared/mapping/fleet_graph_map.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

#include "shared/mapping/scan_insertion.h"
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
  if (!(options.rebuild_tolerance >= 0.0) || !std::isfinite(options.rebuild_tolerance)) {
    return InvalidArgumentError("fleet_graph.rebuild_tolerance: must be >= 0 (m)");
  }
  if (!(options.scratch_share >= 0.0 && options.scratch_share <= 1.0)) {
    return InvalidArgumentError("fleet_graph.scratch_share: must be in [0, 1]");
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

Keyframe FleetGraphMap::AtPose(int n, const Pose2& pose) const {
  const LoopClosureKeyframe& k = closure_.keyframe(n);
  Keyframe at;
  at.seq = static_cast<uint32_t>(k.sequence);
  at.stamp = k.stamp;
  at.pose = pose;
  at.sensor_in_robot = k.sensor_in_robot;
  at.scan = k.scan;
  return at;
}

FleetGraphMap::Inserted FleetGraphMap::Insert(int n, const Pose2& pose, GlobalMap* map) const {
  const LoopClosureKeyframe& k = closure_.keyframe(n);
  // Validated when added; an optimised pose stays finite.
  (void)map->Insert(AtPose(n, pose), ToSeconds(k.stamp));
  Inserted in;
  in.pose = pose;
  in.sensor = pose * k.sensor_in_robot;
  const ScanRays rays = ComputeScanRays(in.sensor, k.scan, options_.map.insertion);
  for (const ScanRays::Ray& r : rays.rays) {
    in.reach = std::max(in.reach, (r.end - rays.origin).norm());
  }
  // The cells a ray touches lie within a cell diagonal of it.
  in.reach += 2.0 * options_.map.resolution;
  return in;
}

GlobalMap FleetGraphMap::BuildFullMap() const {
  GlobalMap map(options_.map);
  for (int n = 0; n < closure_.num_keyframes(); ++n) Insert(n, closure_.pose(n), &map);
  return map;
}

std::vector<Pose2> FleetGraphMap::MapPoses() const {
  std::vector<Pose2> poses;
  poses.reserve(built_at_.size());
  for (const Inserted& in : built_at_) poses.push_back(in.pose);
  return poses;
}

namespace {

// The tiles of the square of half-side `reach` around `centre`.
struct TileBox {
  int tx0, ty0, tx1, ty1;
};
TileBox TilesAround(const Eigen::Vector2d& centre, double reach, double resolution) {
  const double tile_m = kTileSize * resolution;
  return {static_cast<int>(std::floor((centre.x() - reach) / tile_m)),
          static_cast<int>(std::floor((centre.y() - reach) / tile_m)),
          static_cast<int>(std::floor((centre.x() + reach) / tile_m)),
          static_cast<int>(std::floor((centre.y() + reach) / tile_m))};
}

}  // namespace

GlobalMap FleetGraphMap::BuildMap() {
  const int count = closure_.num_keyframes();
  const int before = static_cast<int>(built_at_.size());
  const double res = options_.map.resolution;
  // The keyframes whose rays moved beyond the tolerance, and the tiles they
  // covered and cover now: the only cells that differ from a rebuild.
  std::vector<char> moved(before, 0);
  int moved_count = 0;
  std::unordered_set<TileKey, TileKeyHash> dirty;
  auto mark = [&](const TileBox& b) {
    for (int ty = b.ty0; ty <= b.ty1; ++ty) {
      for (int tx = b.tx0; tx <= b.tx1; ++tx) dirty.insert(TileKey{tx, ty});
    }
  };
  for (int n = 0; n < before; ++n) {
    const Inserted& in = built_at_[n];
    const Pose2 sensor = closure_.pose(n) * closure_.keyframe(n).sensor_in_robot;
    const double shift = (sensor.translation() - in.sensor.translation()).norm() +
                         in.reach * std::abs(NormalizeAngle(sensor.theta() - in.sensor.theta()));
    if (shift <= options_.rebuild_tolerance) continue;
    moved[n] = 1;
    ++moved_count;
    mark(TilesAround(in.sensor.translation(), in.reach, res));
    mark(TilesAround(sensor.translation(), in.reach, res));
  }
  stats_.rebuild_keyframes = 0;
  stats_.rebuild_tiles = 0;
  if (!built_ || moved_count > options_.scratch_share * before) {
    built_.emplace(options_.map);
    built_at_.clear();
    for (int n = 0; n < count; ++n) built_at_.push_back(Insert(n, closure_.pose(n), &*built_));
    stats_.rebuild_keyframes = count;
    return *built_;
  }
  if (moved_count > 0) {
    // Every keyframe on a dirty tile, in arrival order, at the pose it has in
    // the map (the moved ones at their new pose): the dirty tiles' cells as a
    // rebuild from scratch would have them (a cell's value depends only on the
    // keyframes that touch it, in their order).
    GlobalMap part(options_.map);
    auto touches = [&](const TileBox& b) {
      for (int ty = b.ty0; ty <= b.ty1; ++ty) {
        for (int tx = b.tx0; tx <= b.tx1; ++tx) {
          if (dirty.count(TileKey{tx, ty})) return true;
        }
      }
      return false;
    };
    for (int n = 0; n < before; ++n) {
      const Pose2 pose = moved[n] ? closure_.pose(n) : built_at_[n].pose;
      const Pose2 sensor = pose * closure_.keyframe(n).sensor_in_robot;
      if (!touches(TilesAround(sensor.translation(), built_at_[n].reach, res))) continue;
      const Inserted in = Insert(n, pose, &part);
      if (moved[n]) built_at_[n] = in;
      ++stats_.rebuild_keyframes;
    }
    std::vector<TileKey> tiles(dirty.begin(), dirty.end());
    std::sort(tiles.begin(), tiles.end(), [](const TileKey& a, const TileKey& b) {
      return a.ty != b.ty ? a.ty < b.ty : a.tx < b.tx;
    });
    built_->CopyTiles(part, tiles);
    stats_.rebuild_tiles = static_cast<int>(tiles.size());
  }
  for (int n = before; n < count; ++n) {
    built_at_.push_back(Insert(n, closure_.pose(n), &*built_));
    ++stats_.rebuild_keyframes;
  }
  return *built_;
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
  return s;
}

}  // namespace cartomatic::mapping
