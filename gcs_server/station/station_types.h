// What the ground station answers and announces, as typed values (style §1,
// §4): missions, the fleet as it is now, what a subscribing live client gets
// first, and the live messages in between. No JSON and no wire formats here:
// the HTTP layer's views (gcs_server/http/json_views.h) turn these into the
// messages of docs/api.md, in one place.
#ifndef CARTOMATIC_GCS_SERVER_STATION_STATION_TYPES_H_
#define CARTOMATIC_GCS_SERVER_STATION_STATION_TYPES_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "gcs_server/station/keyframe_ledger.h"
#include "gcs_server/station/mission_store.h"
#include "gcs_server/station/station_placement.h"
#include "shared/core/fleet.h"
#include "shared/core/pose2.h"
#include "shared/core/time.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

enum class MissionState : uint8_t {
  kRunning,
  kFinished,  // Every robot finished, or the time limit passed.
  kAborted,   // By the operator, or cut off by a restart.
};
// "running", "finished", "aborted" (docs/api.md, the store's rows).
std::string_view MissionStateName(MissionState state);
std::optional<MissionState> MissionStateFromName(std::string_view name);

// The station's pose graph of a mission's keyframes (station_graph.h), as
// the mission API and the dashboard show it (docs/api.md "map_optimization").
struct MapOptimization {
  int keyframes = 0;  // In the graph.
  int closures = 0;
  int inter_robot_closures = 0;
  int optimizations = 0;       // Rebuilds of the map from optimised poses.
  double last_solve_ms = 0.0;  // Of the last optimisation...
  double max_solve_ms = 0.0;   // ...and the slowest solve so far.
  double last_rebuild_ms = 0.0;
  std::optional<Time> last_t;     // Mission time of the newest keyframe in the last optimisation.
  std::optional<Time> last_wall;  // Station clock when it was applied.
  int queued = 0;                 // Keyframes waiting for the graph then (0: it keeps pace).
  // The closure search's built submaps: held now, the most at once (MB), and
  // how many were freed for the memory bound (built again when searched).
  double submap_mb = 0.0;
  double peak_submap_mb = 0.0;
  int64_t submap_releases = 0;
  bool final = false;  // The final optimisation (mission ended) is applied.
};

// A mission as the operator sees it (docs/api.md "Mission").
struct MissionInfo {
  int64_t id = 0;  // From 1.
  MissionState state = MissionState::kRunning;
  std::vector<int> robots;                 // Taking part.
  Duration time_limit = Duration::zero();  // Zero = none.
  std::string strategy;                    // Empty = the nodes' default.
  Time created{};                          // Station clock (Unix epoch).
  std::optional<Time> started;             // Mission clock of the start command.
  std::optional<Time> ended;               // Mission clock of the end.
  Duration elapsed = Duration::zero();     // Since the start: until the end, or now if running.
  std::optional<MissionEnd> end;           // Why it ended; nullopt while running.
  double explored_m2 = 0.0;                // Last known.
  std::optional<double> coverage;          // Of the reference floor plan, when there is one.
  // Mission clock at which this station, started after the mission, adopted
  // it from the fleet's MissionCommand history; none = a station started it.
  std::optional<Time> adopted;
  // Per robot taking part: keyframes recorded (as the robot reports) vs stored.
  // Known while this station process follows the mission (live, or ended and
  // still taking late uploads); empty for a mission read back from the store.
  std::vector<KeyframeCount> keyframes;
  int map_keyframes = 0;  // Keyframes inserted into the mission's map (same condition).
  // Keyframes its map refused (issue 18: out of the mission's area, over the
  // map's cell cap, malformed); stored all the same (same condition).
  int refused_keyframes = 0;
  // The mission ended and its final map (what the downloads serve) holds
  // every keyframe recorded: GroundStation::FinalMapComplete (same condition).
  bool final_map = false;
  // While this station process holds the mission's graph (the live mission and
  // the one that ended last; not stored).
  std::optional<MapOptimization> optimization;
  // Issue 14 §4: RGB-D keyframes in the mission's 3D map — 0 for a mission
  // this station process follows that has none (RGB-D off: no map3d.ply);
  // unknown for a mission read back from the store whose 3D map is not loaded.
  std::optional<size_t> rgbd_keyframes;
};

// POST /api/v1/missions, already validated for types and ranges by the HTTP layer.
struct StartMissionRequest {
  std::optional<int> robots;           // 1..64; nullopt = every live robot.
  std::optional<Duration> time_limit;  // > 0; nullopt = GroundStationOptions::default_time_limit.
  std::string strategy;                // Empty = the nodes' default.
};

// One robot of the fleet state.
struct FleetRobot {
  RobotStatus status;          // Its latest RobotState sample.
  bool alive = true;           // Its writer is alive and it is not silent.
  Duration since_seen{};       // Station clock since that sample.
  std::string detail;          // Why its last transition happened, or why it was lost.
  std::optional<Pose2> truth;  // The simulator's ground truth, when published (evaluation only).
};

// The fleet as it is now (docs/api.md "fleet").
// Issue 18 §7: whether the mission store can write (a full disk under it),
// in every fleet state (the dashboard's banner, docs/api.md "fleet").
struct StoreHealth {
  bool writable = true;
  std::string reason;                 // Why not, naming no file: "database or disk is full".
  uint64_t waiting = 0;               // Rows kept in memory until space returns.
  uint64_t failed = 0;                // Rows never stored (the write queue full, refused rows).
  std::optional<Time> blocked_since;  // Station clock; none while writable.
};

struct FleetState {
  Time t{};                            // Mission clock: the newest stamp the station has seen.
  Time wall{};                         // Station clock.
  std::optional<MissionInfo> mission;  // The live mission, if any.
  std::vector<FleetRobot> robots;      // By id.
  uint64_t dropped_samples = 0;        // Malformed DDS samples refused by the bridge.
  StoreHealth store;                   // Issue 18 §7.
  // Issue 17 §6: the last start-area placement and what became of it.
  std::optional<PlacementInfo> placement;
};

// Map tiles travel in batches of at most this many (one binary frame each,
// ~260 kB), so that one batch never holds a slow socket for long.
inline constexpr size_t kMaxTilesPerBatch = 64;
using TileBatch = std::vector<mapping::VersionedTile>;
std::vector<TileBatch> SplitIntoBatches(const std::vector<mapping::VersionedTile>& tiles);

// What a client subscribing to the live stream receives first (docs/api.md
// "subscribe"): the mission it resolved to, that mission's tiles it does not
// hold yet, and the fleet state.
struct SubscriptionState {
  std::optional<MissionInfo> mission;  // nullopt: no mission yet (tiles of any mission follow).
  std::vector<TileBatch> tiles;        // Versions above tiles_since, in version order.
  std::optional<FleetState> fleet;     // The station always has one; a fake may not.
  Time wall{};                         // Station clock of the answer.
};

// Frontier centroids of the global map (docs/api.md "frontiers").
struct FrontierUpdate {
  Time t{};  // Mission clock.
  std::vector<Eigen::Vector2d> points;
};

// A live message other than the fleet state and tiles: a mission's state
// change, an event (as stored, with its id), a coverage sample (as stored) or
// frontiers. Rows are sent as they are stored, so a replay sees what was live.
using LiveMessage = std::variant<MissionInfo, EventRow, CoverageRow, FrontierUpdate>;

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STATION_TYPES_H_
