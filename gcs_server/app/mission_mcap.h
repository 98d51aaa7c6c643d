// A finished (or running) mission as one MCAP recording, mission.mcap (issue
// 19 §2; docs/api.md "mission.mcap"): the channels of the Foxglove endpoint
// with the same schemas (foxglove_protocol.h), JSON-encoded, log time =
// mission clock in ns:
//   /robotN/pose   foxglove.PoseInFrame   the stored 1 Hz poses
//   /robotN/state  cartomatic.RobotState  the same samples' pose and mode
//   /robotN/scan   foxglove.LaserScan     every stored keyframe's scan
//   /map/tile/X_Y  foxglove.Grid          each tile's versions, sampled every
//                                         `map_period` of mission time (tile-level)
//   /events        foxglove.Log           the mission's events
//   /commands      foxglove.Log           the operator's and runner's commands
//   /mission       cartomatic.Mission     the mission as it ended
// Chunks are zstd-compressed when the build has libzstd.
#ifndef CARTOMATIC_GCS_SERVER_APP_MISSION_MCAP_H_
#define CARTOMATIC_GCS_SERVER_APP_MISSION_MCAP_H_

#include <string>

#include "gcs_server/app/mission_exports.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {

struct MissionMcapOptions {
  Duration map_period = std::chrono::seconds(10);  // Between sampled map states.
  int max_map_samples = 120;                       // The period grows beyond this.
};

Result<std::string> ExportMissionMcap(MissionSource& source, const MissionMcapOptions& options);
// With the default options (the table's function).
Result<std::string> ExportMissionMcap(MissionSource& source);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_MISSION_MCAP_H_
