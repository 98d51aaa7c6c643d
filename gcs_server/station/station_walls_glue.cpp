// The ground station's side of the walls (station_walls.h, issue 15 §2–4):
// the mission map and the stored keyframes at the station graph's poses into
// mapping::ExtractWalls, outside the station's lock. GroundStation members
// declared in ground_station.h; kept apart from ground_station.cpp.
#include <memory>
#include <string>
#include <vector>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/store_rows.h"
#include "shared/mapping/walls_colour.h"  // Issue 15 §2 (walls5).

namespace cartomatic::gcs {

Result<std::shared_ptr<const MissionWalls>> GroundStation::Walls(int64_t mission) const {
  bool live = false;
  std::shared_ptr<StationGraph> graph;
  {
    std::lock_guard<std::mutex> lock(mu_);
    live = live_mission_ && live_mission_->info.id == mission;
    for (const Live* m : {live_mission_.get(), finishing_.get()}) {
      if (m && m->info.id == mission) graph = m->graph;
    }
  }
  return walls_->Get(mission, live, [&]() -> Result<MissionWalls> {
    // Waits for the final map of an ended mission.
    Result<Grid2D<uint8_t>> map = MissionMap(mission);
    if (!map.ok()) return map.status();
    Result<std::vector<KeyframeRow>> rows = store_->Keyframes(mission);
    if (!rows.ok()) return rows.status();
    std::vector<Keyframe> keyframes;
    std::vector<int> robots;
    keyframes.reserve(rows->size());
    for (const KeyframeRow& row : *rows) {
      keyframes.push_back(KeyframeOfRow(row));
      robots.push_back(row.robot);
    }
    std::vector<mapping::WallScan> scans;
    scans.reserve(keyframes.size());
    for (size_t k = 0; k < keyframes.size(); ++k) {
      const Keyframe& kf = keyframes[k];
      const Pose2 pose = graph ? graph->Corrected(robots[k], kf) : kf.pose;
      scans.push_back(mapping::WallScan{robots[k], pose * kf.sensor_in_robot, &kf.scan});
    }
    Result<mapping::WallsResult> walls =
        mapping::ExtractWalls(*map, scans, walls_->options().walls);
    if (!walls.ok()) return walls.status().WithContext("mission " + std::to_string(mission));
    // Issue 15 §2 (walls5): colour as a type cue where RGB-D is there, on the
    // final walls only (once per mission: the 3D map's points are built for
    // its map3d.ply anyway; live computations every 5 s skip it). A mission
    // without RGB-D keyframes (kNotFound) keeps the LIDAR's types; so does one
    // whose 3D map fails to build (its map3d.ply download reports that).
    if (!live) {
      Result<std::vector<mapping::ColorVoxelPoint>> points = Map3dPoints(mission);
      if (points.ok() && !points->empty()) {
        Result<mapping::WallColourStats> colour =
            mapping::ApplyWallColour(walls->walls, *points, mapping::WallColourOptions{});
        if (!colour.ok()) return colour.status().WithContext("mission " + std::to_string(mission));
      }
    }
    MissionWalls out;
    out.result = std::move(walls).value();
    out.keyframes = keyframes.size();
    return out;
  });
}

std::optional<StationWallsStats> GroundStation::WallsStats() const { return walls_->Stats(); }

}  // namespace cartomatic::gcs
