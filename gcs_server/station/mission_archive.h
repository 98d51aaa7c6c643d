// The station's stored missions, read from the MissionStore as typed values:
// the missions, a past mission's tiles and map (the mosaic of its stored
// tiles), its pose, coverage and event records, and the rebuild of a mission
// left running by a restart. Everything here may block on the store (a read,
// a flush, a commit), so the station calls it with its state lock released.
#ifndef CARTOMATIC_GCS_SERVER_STATION_MISSION_ARCHIVE_H_
#define CARTOMATIC_GCS_SERVER_STATION_MISSION_ARCHIVE_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "gcs_server/station/mission_store.h"
#include "gcs_server/station/station_types.h"
#include "shared/core/fleet.h"
#include "shared/core/grid2d.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

// The one way a keyframe enters a mission's map, live or rebuilt on resume:
// its scan from its pose; `t` stamps the tiles it changes. Errors: GlobalMap::Insert's.
Status InsertKeyframe(const Keyframe& keyframe, Time t, mapping::GlobalMap* map);

// A running mission found in the store, its map rebuilt from its keyframes.
struct ResumedMission {
  MissionInfo info;
  mapping::GlobalMap map;  // Versions continue above the stored ones.
  size_t keyframes = 0;
  Time newest{};  // Mission clock of the newest keyframe.
  // (robot, seq) of every stored keyframe, so that none is stored twice.
  std::vector<std::pair<int, uint32_t>> stored;
};

// Safe for concurrent use (the store is); no state of its own.
class MissionArchive {
 public:
  // `store` is borrowed and must outlive this.
  explicit MissionArchive(MissionStore* store) : store_(store) {}

  // Newest first. Errors: the store's, kDataLoss for a row this build cannot read.
  Result<std::vector<MissionInfo>> Missions() const;
  Result<MissionInfo> Mission(int64_t id) const;  // kNotFound if there is none.
  // Each tile of the mission's global map at its latest version with t <=
  // `until` (all latest without it), in version order.
  Result<std::vector<mapping::VersionedTile>> Tiles(int64_t mission,
                                                    std::optional<Time> until) const;
  // The tiles with a version above `since`, in batches; empty if unreadable.
  std::vector<TileBatch> TilesSince(int64_t mission, uint64_t since) const;
  // The mosaic of the stored tiles. kNotFound without any.
  Result<Grid2D<uint8_t>> Map(int64_t mission) const;
  Result<std::vector<PoseRow>> Poses(int64_t mission) const;
  Result<std::vector<CoverageRow>> Coverage(int64_t mission) const;
  Result<std::vector<EventRow>> Events(int64_t mission) const;

  // The newest mission the store says is running, its map rebuilt from its
  // keyframes in time order (none if no mission is running); older running
  // ones are closed as kServerRestart (only the newest can be resumed).
  Result<std::optional<ResumedMission>> ResumeRunning(
      const mapping::GlobalMapOptions& map_options) const;

  // Commits what the station appended, so that the reads above see it.
  void Sync() const;

 private:
  MissionStore* store_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_MISSION_ARCHIVE_H_
