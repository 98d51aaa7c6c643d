// The ground station's side of the topological map (station_topology.h,
// issue 15 §3–4): one StationTopology per mission, fed the mission's map
// outside the station's lock. GroundStation members declared in
// ground_station.h; kept apart from ground_station.cpp.
#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

Result<std::shared_ptr<const TopologySnapshot>> GroundStation::MissionTopology(
    int64_t mission) const {
  std::shared_ptr<StationTopology> topology;
  bool live = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    live = live_mission_ && live_mission_->info.id == mission;
    const auto it = topology_.find(mission);
    if (it != topology_.end()) topology = it->second;
  }
  if (topology) {
    if (auto fresh = topology->Fresh(/*final=*/!live)) return fresh;
  }
  // MissionMap takes the station's lock only to copy the map; a mission
  // without one (or an unknown id) gets no slot.
  const Result<Grid2D<uint8_t>> map = MissionMap(mission);
  if (!map.ok()) return map.status();
  if (!topology) {
    std::lock_guard<std::mutex> lock(mu_);
    std::shared_ptr<StationTopology>& slot = topology_[mission];
    if (!slot) slot = std::make_shared<StationTopology>(options_.topology, clock_);
    topology = slot;
    while (topology_.size() > kKeptTopology) {
      // The oldest mission id first, never the one asked for.
      topology_.erase(topology_.begin()->first == mission ? std::next(topology_.begin())
                                                          : topology_.begin());
    }
  }
  return topology->Update(*map, /*final=*/!live);
}

std::shared_ptr<const TopologySnapshot> GroundStation::CachedTopology(int64_t mission) const {
  std::shared_ptr<StationTopology> topology;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = topology_.find(mission);
    if (it != topology_.end()) topology = it->second;
  }
  return topology ? topology->Cached() : nullptr;
}

void GroundStation::RefreshTopologyOnTimer(int64_t mission) {
  // At most once per min_interval (MissionTopology returns the fresh result
  // otherwise, after a time check); a mission without a map yet has none. The
  // download reports a failure; the timer has no one to tell but the next try.
  (void)MissionTopology(mission);
}

}  // namespace cartomatic::gcs
