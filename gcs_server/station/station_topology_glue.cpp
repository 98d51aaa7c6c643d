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
    if (!topology_.count(mission)) {
      while (topology_.size() >= kKeptTopology) topology_.erase(topology_.begin());  // Oldest.
      topology_[mission] = std::make_shared<StationTopology>(options_.topology, clock_);
    }
    topology = topology_[mission];
  }
  if (auto fresh = topology->Fresh(/*final=*/!live)) return fresh;
  // MissionMap takes the station's lock only to copy the map.
  const Result<Grid2D<uint8_t>> map = MissionMap(mission);
  if (!map.ok()) return map.status();
  return topology->Update(*map, /*final=*/!live);
}

}  // namespace cartomatic::gcs
