#include "gcs_server/station/pose_corrections.h"

#include <algorithm>
#include <iterator>

namespace cartomatic::gcs {

PoseCorrections PoseCorrections::FromTrajectories(
    const std::vector<mapping::OptimizedPose>& poses) {
  PoseCorrections c;
  for (const mapping::OptimizedPose& p : poses) {
    c.by_robot_[p.robot].emplace_back(p.stamp, p.optimized * p.front_end.inverse());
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
                                std::vector<std::pair<int, Keyframe>> keyframes) {
  std::stable_sort(keyframes.begin(), keyframes.end(),
                   [](const auto& a, const auto& b) { return a.second.stamp < b.second.stamp; });
  mapping::FleetGraphMap graph(options);
  ReplayedGraph out;
  for (const auto& [robot, keyframe] : keyframes) {
    if (!graph.Add(robot, keyframe).ok()) ++out.refused;
  }
  if (graph.num_keyframes() > 0) {
    graph.Optimize();
    out.corrections = PoseCorrections::FromTrajectories(graph.Trajectories());
  }
  out.stats = graph.stats();
  return out;
}

}  // namespace cartomatic::gcs
