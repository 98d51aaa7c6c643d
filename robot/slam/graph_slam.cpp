#include "robot/slam/graph_slam.h"

#include <chrono>

namespace cartomatic::slam {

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
  return s;
}

std::vector<Pose2> GraphSlam::Trajectory() const {
  if (!options_.loop_closure) return plain_;
  std::vector<Pose2> poses;
  poses.reserve(scans_.size());
  for (const ScanRecord& r : scans_) poses.push_back(back_.pose(r.node) * r.offset);
  return poses;
}

}  // namespace cartomatic::slam
