// The ground station's mission store, as the station sees it (design brief
// "SQLite"): missions, robots' keyframes (pose + compressed scan), map tiles
// with versions (MBTiles-like: mission, layer, level, tx, ty, version, data),
// events, pose and coverage samples — everything needed to download or replay
// a mission after a restart.
//
// The interface and its rows live here, beside their user, so the station's
// domain code (algorithm layer) depends on no storage technology. Two
// implementations (style §5) live in gcs_server/storage (mission_store.h
// there has the factories): SQLite (WAL, versioned schema with migrations, one
// writer thread that batches appends per transaction, read-only connections
// for reads) and in memory (tests, and the server's --in-memory mode).
//
// Rows keep mission times as double seconds and names as strings: that is the
// schema. The station converts them to its types in one place (store_rows.h).
//
// Durability contract: Create/UpdateMission are committed before they return.
// Append* queue the row and return at once; the writer commits the queue in one
// transaction per batch window (SqliteStoreOptions::batch_window), so a crash
// loses at most the rows of the last window. Flush() waits until everything
// queued before it is committed.
//
// Rows (both implementations): a keyframe, tile, pose or coverage row of a
// mission that does not exist is refused and counted as failed (the SQLite
// tables reference missions); events may name any mission, 0 for none. A
// keyframe or tile with the key of a stored one, (mission, robot, seq) or
// (mission, layer, level, tx, ty, version), replaces it. Reads of a mission
// without rows return an empty list.
#ifndef CARTOMATIC_GCS_SERVER_STATION_MISSION_STORE_H_
#define CARTOMATIC_GCS_SERVER_STATION_MISSION_STORE_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/map_tiles.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::gcs {

struct MissionRow {
  int64_t id = 0;                   // Assigned by CreateMission (from 1), unless given.
  std::string state = "running";    // "running", "finished", "aborted".
  std::vector<int> robots;          // Robot ids taking part.
  double time_limit_s = 0.0;        // 0 = none.
  std::string strategy;             // Empty = the nodes' default.
  int64_t created_wall_ms = 0;      // Unix epoch ms.
  std::optional<double> started_t;  // Mission clock (s) of the start command.
  std::optional<double> ended_t;
  std::optional<std::string> end_reason;  // "all_finished", "time_limit", "aborted", ...
  double explored_m2 = 0.0;               // Last known.
  std::optional<double> coverage;         // Fraction of the reference map, when known.
  // Mission clock (s) at which a station that started after the mission adopted
  // it (docs/operations.md "A station that starts late"); none = started by a station.
  std::optional<double> adopted_t;
};

struct KeyframeRow {
  int64_t mission = 0;
  int robot = 0;
  uint32_t seq = 0;
  double t = 0.0;  // Mission clock (s).
  Pose2 pose;      // Mission frame.
  // The LIDAR's mount in the robot frame (schema version 5; 0 in older rows).
  Pose2 sensor_in_robot;
  double angle_min = 0.0;
  double angle_increment = 0.0;
  float range_min = 0.0f;
  float range_max = 0.0f;
  std::vector<uint16_t> ranges_mm;  // 0 = invalid return. Stored zlib-compressed.
  // Issue 15 §1: one EncodeIntensity code per range (shared/core/
  // remission.h), or empty (none; rows of older stores). Stored zlib-compressed.
  std::vector<uint8_t> intensities;
};

struct TileRow {
  int64_t mission = 0;
  std::string layer;  // "global" (the station's map) or "robot/<id>" (a robot's own tiles).
  int level = 0;
  int tx = 0;
  int ty = 0;
  uint64_t version = 0;  // Increases on every change within (mission, layer).
  double t = 0.0;        // Mission clock (s) of this version.
  double resolution = 0.05;
  std::array<uint8_t, kTileCells> cells{};  // Stored zlib-compressed.
};

struct EventRow {
  int64_t id = 0;       // Assigned by AppendEvent (from 1, increasing).
  int64_t mission = 0;  // 0 = outside any mission.
  int64_t wall_ms = 0;
  double t = 0.0;                 // Mission clock (s), 0 if unknown.
  std::string kind;               // "command", "mission", "robot", "alert".
  std::string severity = "info";  // "info", "warning", "error".
  std::optional<int> robot;
  std::string who;  // Operator session / "bearer" / "system".
  std::string message;
};

struct PoseRow {
  int64_t mission = 0;
  int robot = 0;
  double t = 0.0;
  Pose2 pose;
  RobotMode mode = RobotMode::kIdle;  // Stored by name (docs/api.md modes).
};

struct CoverageRow {
  int64_t mission = 0;
  double t = 0.0;
  double elapsed_s = 0.0;
  double explored_m2 = 0.0;
  std::optional<double> fraction;
};

// An RGB-D keyframe of the mission's 3D map (issue 14 §4, decimated by the
// robot: ~100 KB at 160 x 120 before compression; the station holds at most
// StationMap3dOptions::max_keyframes of them per mission, which bounds the
// table). Keyed (mission, robot, seq, t): a restarted node numbers from 0
// again, so the stamp tells its keyframes apart, as StationMap3d does.
struct RgbdKeyframeRow {
  int64_t mission = 0;
  int robot = 0;
  uint32_t seq = 0;
  double t = 0.0;  // Mission clock (s) of the frame.
  Pose2 pose;      // Robot pose, mission frame (the robot's estimate).
  // camera_in_robot as its 3 x 4 matrix [R | t], row-major.
  std::array<double, 12> camera_in_robot{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  uint32_t lidar_keyframe_seq = 0;
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  double depth_min = 0.0;
  double depth_max = 0.0;
  std::vector<uint16_t> depth_mm;  // width * height; stored zlib-compressed with rgb.
  std::vector<uint8_t> rgb;        // 3 * width * height, or empty (no colour).
};

struct StoreStats {
  uint64_t queued = 0;     // Rows appended so far.
  uint64_t committed = 0;  // Rows committed so far.
  uint64_t batches = 0;    // Transactions committed by the writer (0 in memory).
  uint64_t failed = 0;     // Rows the writer could not commit (logged).
  std::string last_error;  // Of the last failed batch, empty if none.
  // Issue 18 §7: the store cannot write (a full disk, an I/O error). Its rows
  // wait in the queue, in order, and are written when space returns; what was
  // committed before stays readable. The reason names no file ("database or
  // disk is full", "disk I/O error").
  bool write_blocked = false;
  std::string write_blocked_reason;
  uint64_t waiting = 0;       // Rows appended, not yet committed nor failed.
  uint64_t write_errors = 0;  // Batches that could not be written (each retried).
};

// Thread-safety: safe for concurrent use (the DDS thread appends, the HTTP
// threads read).
class MissionStore {
 public:
  virtual ~MissionStore() = default;

  // Synchronous, committed before they return.
  // mission.id 0: the next id (above every stored one); otherwise that id (a
  // mission adopted with the id the fleet knows it by), kFailedPrecondition
  // (memory) or kInvalidArgument (SQLite's constraint) if it is taken.
  virtual Result<int64_t> CreateMission(const MissionRow& mission) = 0;
  virtual Status UpdateMission(const MissionRow& mission) = 0;  // NotFound if no such id.

  // Queued and committed by the batch writer. AppendEvent assigns and returns the id.
  virtual void AppendKeyframe(KeyframeRow row) = 0;
  virtual void AppendTile(TileRow row) = 0;
  virtual void AppendPose(PoseRow row) = 0;
  virtual void AppendCoverage(CoverageRow row) = 0;
  virtual void AppendRgbdKeyframe(RgbdKeyframeRow row) = 0;
  // Returns 0 if the row was dropped (SQLite write queue full).
  virtual int64_t AppendEvent(EventRow row) = 0;
  // Blocks until every row appended before the call is committed (or failed).
  // OK if no row failed since the previous Flush; otherwise the code of the
  // last failure, with how many rows failed and the last error.
  virtual Status Flush() = 0;

  // Reads see committed rows only.
  virtual Result<std::vector<MissionRow>> ListMissions() const = 0;  // Newest first.
  virtual Result<MissionRow> GetMission(int64_t id) const = 0;
  // For each tile (level, tx, ty) of (mission, layer), its latest version with
  // t <= until (every tile's latest without `until`), ordered by version (ties
  // by level, tx, ty).
  virtual Result<std::vector<TileRow>> LatestTiles(int64_t mission, std::string_view layer,
                                                   std::optional<double> until = {}) const = 0;
  // Tiles of (mission, layer) with a version above `since` (latest version of each).
  virtual Result<std::vector<TileRow>> TilesSince(int64_t mission, std::string_view layer,
                                                  uint64_t since) const = 0;
  // In (robot, seq) order; all robots without `robot`.
  virtual Result<std::vector<KeyframeRow>> Keyframes(int64_t mission,
                                                     std::optional<int> robot = {}) const = 0;
  virtual Result<std::vector<EventRow>> Events(int64_t mission) const = 0;  // In id order.
  virtual Result<std::vector<PoseRow>> Poses(int64_t mission) const = 0;    // (robot, t) order.
  virtual Result<std::vector<CoverageRow>> Coverage(int64_t mission) const = 0;  // t order.
  // In (robot, seq, t) order.
  virtual Result<std::vector<RgbdKeyframeRow>> RgbdKeyframes(int64_t mission) const = 0;

  virtual StoreStats stats() const = 0;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_MISSION_STORE_H_
