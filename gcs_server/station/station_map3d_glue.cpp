// The ground station's side of the 3D map (station_map3d.h, issue 14 §4):
// RGB-D keyframes to the mission that takes the robot's keyframes, the map's
// points at the station graph's poses. GroundStation members declared in
// ground_station.h; kept apart from ground_station.cpp.
#include <algorithm>
#include <cstdio>
#include <string>

#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

void GroundStation::OnRgbdKeyframe(int robot, const RgbdKeyframe& keyframe) {
  std::shared_ptr<StationMap3d> map;
  {
    std::lock_guard<std::mutex> lock(mu_);
    mission_now_ = std::max(mission_now_, keyframe.frame.stamp);
    Live* mission = KeyframeMission(robot);
    if (mission == nullptr) {
      ++rgbd_outside_missions_;
      return;
    }
    std::shared_ptr<StationMap3d>& slot = map3d_[mission->info.id];
    if (!slot) {
      slot = std::make_shared<StationMap3d>(options_.map3d, clock_);
      while (map3d_.size() > kKeptMap3d) map3d_.erase(map3d_.begin());  // Oldest id first.
    }
    map = slot;
  }
  // The frame is copied outside the station's lock.
  if (Status s = map->Add(robot, keyframe); !s.ok()) {
    std::fprintf(stderr, "gcs-server: %s\n", s.ToString().c_str());
  }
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
    return NotFoundError("mission " + std::to_string(mission) +
                         " has no 3D map: no RGB-D keyframes arrived (RGB-D off in the "
                         "scenario?), or the station restarted since");
  }
  if (!graph) {
    // The robots' own poses (no graph), or a mission whose graph is gone:
    // the map stays at the poses it was last built with.
    const int optimization = options_.optimize_map ? -1 : 0;
    return map->Points([](int, Time, const Pose2& p) { return p; }, optimization, kind);
  }
  return map->Points([&graph](int robot, Time stamp,
                              const Pose2& p) { return graph->CorrectedAt(robot, stamp, p); },
                     graph->status().optimizations, kind);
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
