#include "robot/slam/graph_slam.h"

#include <chrono>
#include <cmath>
#include <string>
#include <utility>

namespace cartomatic::slam {

Status ValidateScanRefinementOptions(const ScanRefinementOptions& options) {
  if (options.keyframe_passes < 0) {
    return InvalidArgumentError("refinement.keyframe_passes: must be >= 0");
  }
  for (auto [name, v] : {std::pair{"icp_edge_sigma_xy", options.icp_edge_sigma_xy},
                         {"icp_edge_sigma_theta", options.icp_edge_sigma_theta}}) {
    if (!std::isfinite(v) || v <= 0.0) {
      return InvalidArgumentError(std::string("refinement.") + name + ": must be > 0");
    }
  }
  if (Status s = mapping::ValidateLineMapOptions(options.map); !s.ok()) {
    return s.WithContext("refinement");
  }
  if (Status s = mapping::ValidateRefineOptions(options.icp); !s.ok()) {
    return s.WithContext("refinement");
  }
  return Status::Ok();
}

GraphSlam::GraphSlam(const SlamOptions& slam_options, const GraphSlamOptions& options,
                     const Pose2& start)
    : slam_options_(slam_options),
      options_(options),
      front_(slam_options, start),
      back_(options.closure) {}

GraphSlamUpdate GraphSlam::AddScan(const LaserScan& scan, const std::optional<Pose2>& odometry) {
  GraphSlamUpdate update;
  update.front = front_.AddScan(scan, odometry);
  if (!options_.loop_closure) {
    plain_.push_back(update.front.pose);
    return update;
  }
  if (options_.refinement.enabled) scan_points_.push_back(front_.ScanPoints(scan));
  if (update.front.inserted) {
    mapping::LoopClosureKeyframe k;
    k.trajectory = 0;
    k.sequence = static_cast<int64_t>(scans_.size());
    k.stamp = scan.stamp;
    k.pose = correction_.inverse() * update.front.pose;
    k.sensor_in_robot = slam_options_.sensor_in_robot;
    k.scan = scan;
    k.points = front_.ScanPoints(scan);
    k.low_confidence = update.front.match.low_confidence;
    const Result<bool> solved = back_.AddKeyframe(k);
    CARTO_CHECK(solved.ok());  // Sequences are unique by construction.
    last_node_ = back_.num_keyframes() - 1;
    last_keyframe_front_ = update.front.pose;
    scans_.push_back({last_node_, Pose2()});
    keyframe_scan_.push_back(static_cast<int>(scans_.size()) - 1);
    if (*solved) {
      ApplyOptimization();
      update.optimized = true;
    }
  } else {
    scans_.push_back({last_node_, Between(last_keyframe_front_, update.front.pose)});
  }
  return update;
}

void GraphSlam::ApplyOptimization() {
  // Without the rebuild the front end goes on in its own frame (the back end
  // still sees one continuous odometry).
  if (!options_.rebuild_map) return;
  // The last keyframe moved from its front-end pose to its optimised one:
  // the front end's frame moves with it.
  const auto t0 = std::chrono::steady_clock::now();
  const Pose2 delta = back_.pose(last_node_) * last_keyframe_front_.inverse();
  correction_ = delta * correction_;
  last_keyframe_front_ = back_.pose(last_node_);
  std::vector<SlamOMatic::MapScan> map;
  map.reserve(back_.num_keyframes());
  for (int n = 0; n < back_.num_keyframes(); ++n) {
    map.push_back({back_.pose(n), &back_.keyframe(n).scan});
  }
  front_.RebuildMap(map, delta);
  ++rebuilds_;
  rebuild_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

mapping::PoseGraphSummary GraphSlam::Finish() {
  if (!options_.loop_closure || back_.num_keyframes() == 0) return {};
  const mapping::PoseGraphSummary s = back_.Optimize();
  ApplyOptimization();
  if (options_.refinement.enabled) Refine();
  return s;
}

void GraphSlam::Refine() {
  const auto t0 = std::chrono::steady_clock::now();
  const ScanRefinementOptions& o = options_.refinement;
  const int nk = back_.num_keyframes();
  std::vector<Pose2> keyframes(nk);
  for (int n = 0; n < nk; ++n) keyframes[n] = back_.pose(n);
  auto build = [&] {
    std::vector<mapping::LineMap::Scan> scans;
    scans.reserve(nk);
    for (int n = 0; n < nk; ++n) scans.push_back({keyframes[n], back_.keyframe(n).points});
    return mapping::LineMap::Build(scans, o.map);
  };
  if (o.icp_edges) keyframes = SolveWithIcpEdges();
  for (int pass = 0; pass < o.keyframe_passes; ++pass) {
    const mapping::LineMap map = build();
    std::vector<Pose2> next(nk);
    for (int n = 0; n < nk; ++n) {
      next[n] = mapping::RefinePose(map, back_.keyframe(n).points, keyframes[n], o.icp).pose;
    }
    keyframes = std::move(next);
    ++refine_stats_.keyframe_passes;
  }
  const mapping::LineMap map = build();
  refine_stats_.line_elements = map.size();
  refined_.resize(scans_.size());
  for (size_t k = 0; k < scans_.size(); ++k) {
    const Pose2 initial = keyframes[scans_[k].node] * scans_[k].offset;
    const mapping::RefineResult r = mapping::RefinePose(map, scan_points_[k], initial, o.icp);
    refined_[k] = r.pose;
    ++refine_stats_.scans;
    refine_stats_.accepted += r.accepted;
  }
  refine_stats_.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.rebuild_final_map) return;
  const auto t1 = std::chrono::steady_clock::now();
  // Sized once from the scans' reach, so that it does not grow (re-allocate)
  // scan by scan.
  const mapping::ScanInsertionOptions& ins = slam_options_.insertion;
  Eigen::Vector2d lo = refined_.front().translation(), hi = lo;
  for (int n = 0; n < nk; ++n) {
    const Pose2 sensor = refined_[keyframe_scan_[n]] * slam_options_.sensor_in_robot;
    const LaserScan& scan = back_.keyframe(n).scan;
    for (size_t b = 0; b < scan.ranges.size(); ++b) {
      const bool hit = scan.IsReturn(b) && scan.ranges[b] <= ins.max_insert_range;
      const double r = hit ? scan.ranges[b] : ins.clear_range;
      const double a = sensor.theta() + scan.BeamAngle(b);
      const Eigen::Vector2d p =
          sensor.translation() + r * Eigen::Vector2d(std::cos(a), std::sin(a));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  final_map_.emplace(OccupancyGrid::Covering(slam_options_.resolution, lo.array() - ins.grow_margin,
                                             hi.array() + ins.grow_margin,
                                             slam_options_.occupancy));
  for (int n = 0; n < nk; ++n) {
    mapping::InsertScan(refined_[keyframe_scan_[n]] * slam_options_.sensor_in_robot,
                        back_.keyframe(n).scan, slam_options_.insertion, &*final_map_);
  }
  refine_stats_.map_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
}

std::vector<Pose2> GraphSlam::SolveWithIcpEdges() {
  const ScanRefinementOptions& o = options_.refinement;
  mapping::PoseGraph graph = back_.graph();
  const std::vector<Pose2> poses = graph.poses();
  // The keyframe `node` aligned to the line map of `refs` at their poses.
  auto align = [&](int first, int last, int node) -> std::optional<Pose2> {
    std::vector<mapping::LineMap::Scan> scans;
    for (int m = first; m <= last; ++m) {
      if (m != node) scans.push_back({poses[m], back_.keyframe(m).points});
    }
    const mapping::LineMap map = mapping::LineMap::Build(scans, o.map);
    const mapping::RefineResult r =
        mapping::RefinePose(map, back_.keyframe(node).points, poses[node], o.icp);
    if (!r.accepted) return std::nullopt;
    return r.pose;
  };
  const double ixy = 1.0 / (o.icp_edge_sigma_xy * o.icp_edge_sigma_xy);
  const double ith = 1.0 / (o.icp_edge_sigma_theta * o.icp_edge_sigma_theta);
  const std::vector<mapping::PoseGraphEdge> edges = graph.edges();
  const int last_node = graph.num_nodes() - 1;
  for (const mapping::PoseGraphEdge& e : edges) {
    const bool odometry = e.kind == mapping::EdgeKind::kOdometry;
    // Odometry: the later keyframe against the earlier one. Closure: the
    // keyframe against the submap's keyframes (consecutive nodes from the
    // anchor: one trajectory here).
    const int last =
        odometry ? e.from : std::min(last_node, e.from + options_.closure.submap_keyframes - 1);
    const std::optional<Pose2> aligned = align(e.from, last, e.to);
    if (!aligned) continue;
    mapping::PoseGraphEdge icp;
    icp.from = e.from;
    icp.to = e.to;
    icp.measurement = Between(poses[e.from], *aligned);
    icp.information = Eigen::Vector3d(ixy, ixy, ith).asDiagonal();
    icp.kind = e.kind;
    icp.robust = !odometry;
    if (graph.AddEdge(icp).ok()) ++refine_stats_.icp_edges;
  }
  graph.Optimize(options_.closure.solver);
  return graph.poses();
}

std::vector<Pose2> GraphSlam::Trajectory() const {
  if (!options_.loop_closure) return plain_;
  if (!refined_.empty()) return refined_;
  std::vector<Pose2> poses;
  poses.reserve(scans_.size());
  for (const ScanRecord& r : scans_) poses.push_back(back_.pose(r.node) * r.offset);
  return poses;
}

}  // namespace cartomatic::slam
