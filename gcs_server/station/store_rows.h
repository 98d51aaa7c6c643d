// The station's values as MissionStore rows and back, in one place: the
// schema keeps mission times as double seconds, names as strings and scan
// ranges as millimetres (gcs_server/station/mission_store.h); the station
// speaks Time, enums and core types. Also the mosaic of a mission's stored
// tiles: the map of a past mission.
#ifndef CARTOMATIC_GCS_SERVER_STATION_STORE_ROWS_H_
#define CARTOMATIC_GCS_SERVER_STATION_STORE_ROWS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "gcs_server/station/mission_store.h"
#include "gcs_server/station/station_types.h"
#include "shared/core/fleet.h"
#include "shared/core/grid2d.h"
#include "shared/core/rgbd.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

// The store's layer of the station's global map (robots' own tiles are "robot/<id>").
inline constexpr char kGlobalLayer[] = "global";
std::string RobotLayer(int robot);

// Mission seconds of a row as a Time, rounded to the nearest microsecond (so
// that ToSeconds and back is the identity on the clock's grid).
Time TimeOfSeconds(double seconds);
// Unix milliseconds of a station-clock time (the rows' and the API's `wall_ms`).
int64_t UnixMillis(Time wall);

// Errors: kDataLoss naming the mission and the field for a state or an end
// reason this build does not know. `elapsed` is ended - started (zero while
// running: only the station knows "now").
Result<MissionInfo> MissionOfRow(const MissionRow& row);
MissionRow RowOfMission(const MissionInfo& mission);

// A keyframe as stored: its ranges in millimetres as the Keyframe message
// carried them (EncodeRangeMm; 0 = no valid return), with the LIDAR's mount
// (schema version 5; rows of older stores read as mount 0, the simulated
// LIDAR's, sim::LidarOptions::mount).
KeyframeRow RowOfKeyframe(int64_t mission, int robot, const Keyframe& keyframe);
Keyframe KeyframeOfRow(const KeyframeRow& row);

// An RGB-D keyframe of the 3D map as stored (issue 14 §4), and back: the
// frame's stamp rounds to the microsecond as every row time does.
// RgbdKeyframeOfRow fails (kDataLoss naming the keyframe) on a row whose frame
// does not validate (RgbdFrame::Validate).
RgbdKeyframeRow RowOfRgbdKeyframe(int64_t mission, int robot, const RgbdKeyframe& keyframe);
Result<RgbdKeyframe> RgbdKeyframeOfRow(const RgbdKeyframeRow& row);

mapping::VersionedTile TileOfRow(const TileRow& row);
TileRow RowOfTile(int64_t mission, std::string layer, const mapping::VersionedTile& tile);

// One grid covering every stored tile, unknown where none says otherwise.
// REQUIRES: rows is not empty; all rows have the same resolution.
Grid2D<uint8_t> MosaicOfTileRows(const std::vector<TileRow>& rows);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STORE_ROWS_H_
