// GroundStation's reads of a mission: its tiles, a new subscriber's state, its
// map, poses, coverage and events — from the live mission under the lock, or
// from the store (MissionArchive) outside it once the final map is written.
// The rest of GroundStation is in ground_station.cpp.
#include <mutex>
#include <string>

#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

Result<std::vector<mapping::VersionedTile>> GroundStation::Tiles(int64_t mission,
                                                                 std::optional<Time> until) const {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (live_mission_ && live_mission_->info.id == mission && !until) {
      return live_mission_->map.TilesSince(0);
    }
  }
  AwaitFinalMap(mission);
  return archive_.Tiles(mission, until);
}

Result<SubscriptionState> GroundStation::SubscriptionFor(std::optional<int64_t> mission,
                                                         uint64_t tiles_since) const {
  int64_t id = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (mission) {
      id = *mission;
    } else if (live_mission_) {
      id = live_mission_->info.id;
    }
    if (live_mission_ && live_mission_->info.id == id) {
      SubscriptionState state;
      state.mission = WithElapsed(live_mission_->info);
      state.tiles = SplitIntoBatches(live_mission_->map.TilesSince(tiles_since));
      state.wall = clock_->Now();
      state.fleet = FleetLocked(state.wall);
      return state;
    }
  }
  // Not the live mission: the asked or the last one from the store (or none
  // at all), read outside the lock.
  Result<std::vector<MissionInfo>> missions = archive_.Missions();
  if (!missions.ok()) return missions.status();
  SubscriptionState state;
  for (const MissionInfo& m : *missions) {
    if (id == 0 || m.id == id) {
      state.mission = m;
      break;
    }
  }
  if (id != 0 && !state.mission) return NotFoundError("no mission " + std::to_string(id));
  if (state.mission) state.tiles = archive_.TilesSince(state.mission->id, tiles_since);
  std::lock_guard<std::mutex> lock(mu_);
  if (state.mission) {
    if (std::optional<MissionInfo> known = KnownMission(state.mission->id)) state.mission = known;
  }
  state.wall = clock_->Now();
  state.fleet = FleetLocked(state.wall);
  return state;
}

Result<Grid2D<uint8_t>> GroundStation::MissionMap(int64_t mission) const {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (live_mission_ && live_mission_->info.id == mission) {
      if (live_mission_->map.empty())
        return NotFoundError("mission " + std::to_string(mission) + " has no map yet");
      return live_mission_->map.Encoded();
    }
  }
  AwaitFinalMap(mission);
  return archive_.Map(mission);
}

Result<std::vector<PoseRow>> GroundStation::Poses(int64_t mission) const {
  AwaitFinalMap(mission);
  Result<std::vector<PoseRow>> rows = archive_.Poses(mission);
  if (!rows.ok()) return rows.status();
  return Optimized(mission, std::move(rows).value());
}

Result<std::vector<CoverageRow>> GroundStation::CoverageSamples(int64_t mission) const {
  return archive_.Coverage(mission);
}

Result<std::vector<EventRow>> GroundStation::Events(int64_t mission) const {
  return archive_.Events(mission);
}

std::optional<int64_t> GroundStation::live_mission() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!live_mission_) return std::nullopt;
  return live_mission_->info.id;
}

Time GroundStation::mission_now() const {
  std::lock_guard<std::mutex> lock(mu_);
  return mission_now_;
}

}  // namespace cartomatic::gcs
