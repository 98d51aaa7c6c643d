// The ground station's side of the objects (station_objects.h, issue 16
// §3-4): detections to the mission that takes the robot's keyframes, the
// fused objects at the station graph's poses. GroundStation members declared
// in ground_station.h; kept apart from ground_station.cpp.
#include <algorithm>
#include <cstdio>
#include <string>

#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

void GroundStation::OnObjectDetection(int robot, const ObjectDetection& detection) {
  std::shared_ptr<StationObjects> objects;
  {
    std::lock_guard<std::mutex> lock(mu_);
    mission_now_ = mission_clock_.Observe(robot, detection.stamp);
    Live* mission = KeyframeMission(robot);
    if (mission == nullptr) {
      ++objects_outside_missions_;
      return;
    }
    std::shared_ptr<StationObjects>& slot = objects_[mission->info.id];
    if (!slot) {
      slot = std::make_shared<StationObjects>(options_.objects, clock_);
      while (objects_.size() > kKeptObjects) objects_.erase(objects_.begin());  // Oldest first.
    }
    objects = slot;
  }
  // The detection (and its crop) is copied outside the station's lock.
  if (Status s = objects->Add(robot, detection); !s.ok()) {
    std::fprintf(stderr, "gcs-server: %s\n", s.ToString().c_str());
  }
}

Result<ObjectsSnapshot> GroundStation::Objects(int64_t mission) const {
  std::shared_ptr<StationObjects> objects;
  std::shared_ptr<StationGraph> graph;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = objects_.find(mission);
    if (it != objects_.end()) objects = it->second;
    for (const Live* m : {live_mission_.get(), finishing_.get()}) {
      if (m && m->info.id == mission) graph = m->graph;
    }
  }
  if (!objects) {
    return NotFoundError("mission " + std::to_string(mission) +
                         " has no objects: no detections arrived (RGB-D or the detector off?), "
                         "or the station restarted since");
  }
  if (!graph) {
    // The robots' own poses (no graph), or a mission whose graph is gone:
    // the objects stay where they were last fused.
    const int optimization = options_.optimize_map ? -1 : 0;
    return objects->Snapshot([](int, Time, const Pose2& p) { return p; }, optimization);
  }
  return objects->Snapshot([&graph](int robot, Time stamp,
                                    const Pose2& p) { return graph->CorrectedAt(robot, stamp, p); },
                           graph->status().optimizations);
}

uint64_t GroundStation::ObjectsVersion(int64_t mission) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = objects_.find(mission);
  return it == objects_.end() ? 0 : it->second->version();
}

}  // namespace cartomatic::gcs
