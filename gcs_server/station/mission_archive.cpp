#include "gcs_server/station/mission_archive.h"

#include <algorithm>
#include <string>

#include "gcs_server/station/store_rows.h"

namespace cartomatic::gcs {

Status InsertKeyframe(const Keyframe& keyframe, Time t, mapping::GlobalMap* map) {
  return map->Insert(keyframe, ToSeconds(t));
}

Result<std::vector<MissionInfo>> MissionArchive::Missions() const {
  Result<std::vector<MissionRow>> rows = store_->ListMissions();
  if (!rows.ok()) return rows.status();
  std::vector<MissionInfo> missions;
  missions.reserve(rows->size());
  for (const MissionRow& row : *rows) {
    Result<MissionInfo> mission = MissionOfRow(row);
    if (!mission.ok()) return mission.status();
    missions.push_back(std::move(mission).value());
  }
  return missions;
}

Result<MissionInfo> MissionArchive::Mission(int64_t id) const {
  Result<MissionRow> row = store_->GetMission(id);
  if (!row.ok()) return row.status();
  return MissionOfRow(*row);
}

Result<std::vector<mapping::VersionedTile>> MissionArchive::Tiles(int64_t mission,
                                                                  std::optional<Time> until) const {
  Sync();
  Result<MissionRow> row = store_->GetMission(mission);
  if (!row.ok()) return row.status();
  Result<std::vector<TileRow>> rows = store_->LatestTiles(
      mission, kGlobalLayer, until ? std::optional<double>(ToSeconds(*until)) : std::nullopt);
  if (!rows.ok()) return rows.status();
  std::vector<mapping::VersionedTile> tiles;
  tiles.reserve(rows->size());
  for (const TileRow& r : *rows) tiles.push_back(TileOfRow(r));
  return tiles;
}

std::vector<TileBatch> MissionArchive::TilesSince(int64_t mission, uint64_t since) const {
  Sync();
  Result<std::vector<TileRow>> rows = store_->TilesSince(mission, kGlobalLayer, since);
  if (!rows.ok()) return {};
  std::vector<mapping::VersionedTile> tiles;
  tiles.reserve(rows->size());
  for (const TileRow& r : *rows) tiles.push_back(TileOfRow(r));
  return SplitIntoBatches(tiles);
}

Result<Grid2D<uint8_t>> MissionArchive::Map(int64_t mission) const {
  Sync();
  Result<MissionRow> row = store_->GetMission(mission);
  if (!row.ok()) return row.status();
  Result<std::vector<TileRow>> tiles = store_->LatestTiles(mission, kGlobalLayer);
  if (!tiles.ok()) return tiles.status();
  if (tiles->empty()) return NotFoundError("mission " + std::to_string(mission) + " has no map");
  return MosaicOfTileRows(*tiles);
}

Result<std::vector<PoseRow>> MissionArchive::Poses(int64_t mission) const {
  Sync();
  return store_->Poses(mission);
}

Result<std::vector<CoverageRow>> MissionArchive::Coverage(int64_t mission) const {
  Sync();
  return store_->Coverage(mission);
}

Result<std::vector<EventRow>> MissionArchive::Events(int64_t mission) const {
  Sync();
  return store_->Events(mission);
}

Result<std::optional<ResumedMission>> MissionArchive::ResumeRunning(
    const mapping::GlobalMapOptions& map_options) const {
  Result<std::vector<MissionRow>> missions = store_->ListMissions();
  if (!missions.ok()) return missions.status();
  std::optional<ResumedMission> resumed;
  for (const MissionRow& row : *missions) {  // Newest first.
    if (row.state != MissionStateName(MissionState::kRunning)) continue;
    if (resumed) {
      MissionRow closed = row;
      closed.state = MissionStateName(MissionState::kAborted);
      closed.end_reason = std::string(MissionEndName(MissionEnd::kServerRestart));
      CARTO_RETURN_IF_ERROR(store_->UpdateMission(closed));
      continue;
    }
    const std::string context = "resuming mission " + std::to_string(row.id);
    Result<MissionInfo> info = MissionOfRow(row);
    if (!info.ok()) return info.status().WithContext(context);
    Result<std::vector<KeyframeRow>> keyframes = store_->Keyframes(row.id);
    if (!keyframes.ok()) return keyframes.status().WithContext(context);
    std::vector<KeyframeRow> ordered = std::move(keyframes).value();
    std::sort(ordered.begin(), ordered.end(),
              [](const KeyframeRow& a, const KeyframeRow& b) { return a.t < b.t; });
    ResumedMission r{
        std::move(info).value(), mapping::GlobalMap(map_options), ordered.size(), Time(), {}};
    r.stored.reserve(ordered.size());
    for (const KeyframeRow& stored : ordered) {
      r.stored.emplace_back(stored.robot, stored.seq);
      const Keyframe keyframe = KeyframeOfRow(stored);
      (void)InsertKeyframe(keyframe, keyframe.stamp, &r.map);
      r.newest = std::max(r.newest, keyframe.stamp);
    }
    Result<std::vector<TileRow>> tiles = store_->LatestTiles(row.id, kGlobalLayer);
    if (!tiles.ok()) return tiles.status().WithContext(context);
    uint64_t max_version = 0;
    for (const TileRow& t : *tiles) max_version = std::max(max_version, t.version);
    r.map.ResumeVersionsAbove(max_version);
    resumed = std::move(r);
  }
  return resumed;
}

void MissionArchive::Sync() const { (void)store_->Flush(); }

}  // namespace cartomatic::gcs
