// The ground station's side of the 3D map (station_map3d.h, issue 14 §4):
// RGB-D keyframes to the mission that takes the robot's keyframes and to the
// store (rgbd_keyframes, schema version 3), the map's points at the station
// graph's poses, and the map of a mission the station no longer holds (it
// restarted since) rebuilt from the store. GroundStation members declared in
// ground_station.h; kept apart from ground_station.cpp.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/pose_corrections.h"
#include "gcs_server/station/store_rows.h"

namespace cartomatic::gcs {

void GroundStation::OnRgbdKeyframe(int robot, const RgbdKeyframe& keyframe) {
  std::shared_ptr<StationMap3d> map;
  int64_t id = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    mission_now_ = mission_clock_.Observe(robot, keyframe.frame.stamp);
    Live* mission = KeyframeMission(robot);
    if (mission == nullptr) {
      ++rgbd_outside_missions_;
      return;
    }
    id = mission->info.id;
    const auto it = map3d_.find(id);
    map = it != map3d_.end()
              ? it->second
              : KeepMap3dLocked(id, std::make_shared<StationMap3d>(options_.map3d, clock_));
  }
  // The frame is copied outside the station's lock; stored once, when new
  // (a re-sent keyframe is a repeat), and only what the map holds: the
  // map's max_keyframes bounds the table too.
  Result<bool> added = map->Add(robot, keyframe);
  if (!added.ok()) {
    std::fprintf(stderr, "gcs-server: %s\n", added.status().ToString().c_str());
  } else if (*added) {
    store_->AppendRgbdKeyframe(RowOfRgbdKeyframe(id, robot, keyframe));
  }
}

std::shared_ptr<StationMap3d> GroundStation::KeepMap3dLocked(
    int64_t mission, std::shared_ptr<StationMap3d> map) const {
  auto [it, inserted] = map3d_.try_emplace(mission, std::move(map));
  std::shared_ptr<StationMap3d> kept = it->second;
  while (map3d_.size() > kKeptMap3d) map3d_.erase(map3d_.begin());  // Oldest id first.
  std::erase_if(stored_poses_, [this](const auto& e) { return !map3d_.contains(e.first); });
  return kept;
}

Result<std::shared_ptr<StationMap3d>> GroundStation::LoadStoredMap3d(int64_t mission) const {
  Result<std::vector<RgbdKeyframeRow>> rows = store_->RgbdKeyframes(mission);
  if (!rows.ok()) {
    return rows.status().WithContext("the 3D map of mission " + std::to_string(mission));
  }
  if (rows->empty()) {
    return NotFoundError("mission " + std::to_string(mission) +
                         " has no 3D map: no RGB-D keyframe of it reached the station "
                         "(RGB-D off in the scenario?)");
  }
  auto map = std::make_shared<StationMap3d>(options_.map3d, clock_);
  size_t bad = 0;
  std::string first_error;
  for (const RgbdKeyframeRow& row : *rows) {
    Result<RgbdKeyframe> keyframe = RgbdKeyframeOfRow(row);
    Status s = keyframe.ok() ? map->Add(row.robot, *keyframe).status() : keyframe.status();
    if (!s.ok() && bad++ == 0) first_error = s.ToString();
  }
  if (bad > 0) {
    // Reported, not hidden: the map is served from the rest.
    std::fprintf(stderr,
                 "gcs-server: mission %lld: %zu of %zu stored RGB-D keyframes not used: %s\n",
                 static_cast<long long>(mission), bad, rows->size(), first_error.c_str());
  }
  return map;
}

Result<std::shared_ptr<const PoseCorrections>> GroundStation::ReplayStoredPoses(
    int64_t mission) const {
  if (!options_.optimize_map) return std::shared_ptr<const PoseCorrections>();
  Result<std::vector<KeyframeRow>> rows = store_->Keyframes(mission);
  if (!rows.ok()) {
    return rows.status().WithContext("the keyframe poses of mission " + std::to_string(mission));
  }
  if (rows->empty()) return std::shared_ptr<const PoseCorrections>();
  std::vector<std::pair<int, Keyframe>> keyframes;
  keyframes.reserve(rows->size());
  for (const KeyframeRow& row : *rows) keyframes.emplace_back(row.robot, KeyframeOfRow(row));
  mapping::FleetGraphMapOptions graph = options_.graph.graph;
  graph.map = options_.map;
  const auto t0 = std::chrono::steady_clock::now();
  ReplayedGraph replayed = ReplayStoredGraph(graph, std::move(keyframes));
  std::fprintf(
      stderr,
      "gcs-server: mission %lld's 3D map at the replayed graph's poses: %zu keyframes "
      "(%zu refused), %d closures, %.0f ms\n",
      static_cast<long long>(mission), replayed.corrections.size(), replayed.refused,
      replayed.stats.closures,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return std::make_shared<const PoseCorrections>(std::move(replayed.corrections));
}

Result<std::vector<mapping::ColorVoxelPoint>> GroundStation::Map3dPoints(
    int64_t mission, mapping::ColorMap3d::PointKind kind) const {
  std::shared_ptr<StationMap3d> map;
  std::shared_ptr<StationGraph> graph;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = map3d_.find(mission);
    if (it != map3d_.end()) map = it->second;
    for (const Live* m : {live_mission_.get(), finishing_.get()}) {
      if (m && m->info.id == mission) graph = m->graph;
    }
  }
  if (!map) {
    // Not in memory: a mission of an earlier run of the station (or evicted),
    // rebuilt from its stored keyframes. A mission that is no longer live is
    // at its final poses (its graph is gone with the run that had it).
    // Placed at the best poses the store gives: its LIDAR keyframes' graph
    // replayed and solved (the corrections of the run that had it are not
    // stored).
    Result<std::shared_ptr<StationMap3d>> loaded = LoadStoredMap3d(mission);
    if (!loaded.ok()) return loaded.status();
    Result<std::shared_ptr<const PoseCorrections>> poses = ReplayStoredPoses(mission);
    if (!poses.ok()) return poses.status();
    std::lock_guard<std::mutex> lock(mu_);
    map = KeepMap3dLocked(mission, std::move(loaded).value());
    if (*poses && map3d_.contains(mission)) stored_poses_.try_emplace(mission, *poses);
  }
  if (!graph) {
    // The robots' own poses (no graph), the replayed graph's of a mission
    // loaded from the store, or a mission whose graph is gone: the map stays
    // at the poses it was last built with.
    const int optimization = options_.optimize_map ? -1 : 0;
    std::shared_ptr<const PoseCorrections> poses;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (const auto it = stored_poses_.find(mission); it != stored_poses_.end()) {
        poses = it->second;
      }
    }
    if (poses) {
      return map->Points([&poses](int robot, Time stamp,
                                  const Pose2& p) { return poses->CorrectedAt(robot, stamp, p); },
                         optimization, kind);
    }
    return map->Points([](int, Time, const Pose2& p) { return p; }, optimization, kind);
  }
  return map->Points([&graph](int robot, Time stamp,
                              const Pose2& p) { return graph->CorrectedAt(robot, stamp, p); },
                     graph->status().optimizations, kind);
}

std::optional<size_t> GroundStation::Map3dKeyframesLocked(int64_t mission) const {
  const auto it = map3d_.find(mission);
  if (it == map3d_.end()) return std::nullopt;
  return it->second->keyframes();
}

std::optional<StationMap3dStats> GroundStation::Map3dStats(int64_t mission) const {
  std::shared_ptr<StationMap3d> map;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = map3d_.find(mission);
    if (it == map3d_.end()) return std::nullopt;
    map = it->second;
  }
  return map->Stats();
}

}  // namespace cartomatic::gcs
