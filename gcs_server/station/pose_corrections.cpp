#include "gcs_server/station/pose_corrections.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iterator>

namespace cartomatic::gcs {

Pose2 FitGauge(const std::vector<mapping::OptimizedPose>& poses, const GaugeAlignment& options) {
  if (!options.enabled || poses.size() < std::max<size_t>(options.min_keyframes, 1)) {
    return Pose2();
  }
  Eigen::Vector2d mo = Eigen::Vector2d::Zero(), mf = Eigen::Vector2d::Zero();
  for (const mapping::OptimizedPose& p : poses) {
    mo += p.optimized.translation();
    mf += p.front_end.translation();
  }
  mo /= static_cast<double>(poses.size());
  mf /= static_cast<double>(poses.size());
  double dot = 0.0, cross = 0.0, spread = 0.0;
  for (const mapping::OptimizedPose& p : poses) {
    const Eigen::Vector2d a = p.optimized.translation() - mo;
    const Eigen::Vector2d b = p.front_end.translation() - mf;
    dot += a.dot(b);
    cross += a.x() * b.y() - a.y() * b.x();
    spread += a.squaredNorm();
  }
  const bool spread_enough =
      std::sqrt(spread / static_cast<double>(poses.size())) >= options.min_spread;
  const double angle = spread_enough ? std::atan2(cross, dot) : 0.0;
  const Eigen::Rotation2Dd r(angle);
  const Eigen::Vector2d t = mf - r * mo;
  return Pose2(t.x(), t.y(), angle);
}

PoseCorrections PoseCorrections::FromTrajectories(const std::vector<mapping::OptimizedPose>& poses,
                                                  const GaugeAlignment& gauge) {
  PoseCorrections c;
  c.gauge_ = FitGauge(poses, gauge);
  for (const mapping::OptimizedPose& p : poses) {
    c.by_robot_[p.robot].emplace_back(p.stamp, c.gauge_ * p.optimized * p.front_end.inverse());
  }
  for (auto& [robot, list] : c.by_robot_) {
    std::stable_sort(list.begin(), list.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  return c;
}

Pose2 PoseCorrections::CorrectedAt(int robot, Time stamp, const Pose2& front_end) const {
  const auto r = by_robot_.find(robot);
  if (r == by_robot_.end() || r->second.empty()) return front_end;
  const std::vector<std::pair<Time, Pose2>>& c = r->second;
  auto it = std::lower_bound(c.begin(), c.end(), stamp,
                             [](const std::pair<Time, Pose2>& e, Time t) { return e.first < t; });
  if (it == c.end()) {
    --it;
  } else if (it != c.begin() && stamp - std::prev(it)->first < it->first - stamp) {
    --it;  // The nearer of the two around `stamp`.
  }
  return it->second * front_end;
}

size_t PoseCorrections::size() const {
  size_t n = 0;
  for (const auto& [robot, list] : by_robot_) n += list.size();
  return n;
}

ReplayedGraph ReplayStoredGraph(const mapping::FleetGraphMapOptions& options,
                                std::vector<std::pair<int, Keyframe>> keyframes,
                                const GaugeAlignment& gauge) {
  std::stable_sort(keyframes.begin(), keyframes.end(),
                   [](const auto& a, const auto& b) { return a.second.stamp < b.second.stamp; });
  mapping::FleetGraphMap graph(options);
  ReplayedGraph out;
  for (const auto& [robot, keyframe] : keyframes) {
    if (!graph.Add(robot, keyframe).ok()) ++out.refused;
  }
  if (graph.num_keyframes() > 0) {
    graph.Optimize();
    out.corrections = PoseCorrections::FromTrajectories(graph.Trajectories(), gauge);
  }
  out.stats = graph.stats();
  return out;
}

}  // namespace cartomatic::gcs
