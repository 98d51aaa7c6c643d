#include "gcs_server/storage/schema.h"

#include <string>

namespace cartomatic::gcs::internal {
namespace {

// Version 1. Tables after RTAB-Map's database (keyframes: pose + compressed
// scan) and MBTiles (tiles addressed by layer, level, column, row), design
// brief "SQLite". Child tables reference missions so that a row of a mission
// that does not exist is refused; events do not, because they are the log and
// may name no mission (0).
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE missions (
  id INTEGER PRIMARY KEY,
  state TEXT NOT NULL,
  time_limit_s REAL NOT NULL,
  strategy TEXT NOT NULL,
  created_wall_ms INTEGER NOT NULL,
  started_t REAL,
  ended_t REAL,
  end_reason TEXT,
  explored_m2 REAL NOT NULL,
  coverage REAL
);

-- The robots of a mission in the order the mission lists them.
CREATE TABLE mission_robots (
  mission INTEGER NOT NULL REFERENCES missions (id),
  position INTEGER NOT NULL,
  robot INTEGER NOT NULL,
  PRIMARY KEY (mission, position)
) WITHOUT ROWID;

-- ranges: zlib of the uint16 little-endian array of `beams` ranges in mm.
CREATE TABLE keyframes (
  mission INTEGER NOT NULL REFERENCES missions (id),
  robot INTEGER NOT NULL,
  seq INTEGER NOT NULL,
  t REAL NOT NULL,
  x REAL NOT NULL,
  y REAL NOT NULL,
  theta REAL NOT NULL,
  angle_min REAL NOT NULL,
  angle_increment REAL NOT NULL,
  range_min REAL NOT NULL,
  range_max REAL NOT NULL,
  beams INTEGER NOT NULL,
  ranges BLOB NOT NULL,
  PRIMARY KEY (mission, robot, seq)
);

-- Every version of every tile; data: zlib of the 64 x 64 cells, row-major.
CREATE TABLE map_tiles (
  mission INTEGER NOT NULL REFERENCES missions (id),
  layer TEXT NOT NULL,
  level INTEGER NOT NULL,
  tx INTEGER NOT NULL,
  ty INTEGER NOT NULL,
  version INTEGER NOT NULL,
  t REAL NOT NULL,
  resolution REAL NOT NULL,
  data BLOB NOT NULL,
  PRIMARY KEY (mission, layer, level, tx, ty, version)
);
-- "Latest version of each tile with t <= until": covers the per-tile
-- MAX(version) so that the scan never reads the BLOBs of older versions.
CREATE INDEX map_tiles_by_tile_time ON map_tiles (mission, layer, level, tx, ty, t, version);
-- "Tiles with a version above since": a range scan for a resuming client,
-- covering too (the tile's key is in it).
CREATE INDEX map_tiles_by_version ON map_tiles (mission, layer, version, level, tx, ty);

CREATE TABLE events (
  id INTEGER PRIMARY KEY,
  mission INTEGER NOT NULL,
  wall_ms INTEGER NOT NULL,
  t REAL NOT NULL,
  kind TEXT NOT NULL,
  severity TEXT NOT NULL,
  robot INTEGER,
  who TEXT NOT NULL,
  message TEXT NOT NULL
);
CREATE INDEX events_by_mission ON events (mission, id);

CREATE TABLE poses (
  mission INTEGER NOT NULL REFERENCES missions (id),
  robot INTEGER NOT NULL,
  t REAL NOT NULL,
  x REAL NOT NULL,
  y REAL NOT NULL,
  theta REAL NOT NULL,
  mode TEXT NOT NULL
);
CREATE INDEX poses_by_robot_time ON poses (mission, robot, t);

CREATE TABLE coverage (
  mission INTEGER NOT NULL REFERENCES missions (id),
  t REAL NOT NULL,
  elapsed_s REAL NOT NULL,
  explored_m2 REAL NOT NULL,
  fraction REAL
);
CREATE INDEX coverage_by_time ON coverage (mission, t);
)sql";

// Version 2 (issue 13): the mission time at which a station that started late
// adopted the mission; NULL for the missions a station started.
constexpr const char* kSchemaV2 = R"sql(
ALTER TABLE missions ADD COLUMN adopted_t REAL;
)sql";

// Version 3 (issue 14 §4): the RGB-D keyframes of the 3D map, so that a
// restarted station serves the map3d.ply of its missions. camera: the 12
// float64 little-endian of camera_in_robot's [R | t], row-major; data: zlib of
// the uint16 little-endian depths (width * height) followed, when has_rgb, by
// the RGB8 pixels (3 * width * height).
constexpr const char* kSchemaV3 = R"sql(
CREATE TABLE rgbd_keyframes (
  mission INTEGER NOT NULL REFERENCES missions (id),
  robot INTEGER NOT NULL,
  seq INTEGER NOT NULL,
  t REAL NOT NULL,
  x REAL NOT NULL,
  y REAL NOT NULL,
  theta REAL NOT NULL,
  camera BLOB NOT NULL,
  lidar_seq INTEGER NOT NULL,
  width INTEGER NOT NULL,
  height INTEGER NOT NULL,
  fx REAL NOT NULL,
  fy REAL NOT NULL,
  cx REAL NOT NULL,
  cy REAL NOT NULL,
  depth_min REAL NOT NULL,
  depth_max REAL NOT NULL,
  has_rgb INTEGER NOT NULL,
  data BLOB NOT NULL,
  PRIMARY KEY (mission, robot, seq, t)
);
)sql";

// Version 4 (issue 15 §1): keyframe intensities, zlib of one uint8 code per
// beam (EncodeIntensity); NULL for keyframes without (and older rows).
constexpr const char* kSchemaV4 = R"sql(
ALTER TABLE keyframes ADD COLUMN intensities BLOB;
)sql";

// Version 5 (issue 14, rgbd11): the LIDAR's mount in the robot frame (m, m,
// rad), so that a keyframe read back is inserted from where its scan was
// taken. Rows of older stores read as mount 0 (the simulated LIDAR sits at
// the robot's centre, as every robot's mount did when they were written).
constexpr const char* kSchemaV5 = R"sql(
ALTER TABLE keyframes ADD COLUMN sensor_x REAL NOT NULL DEFAULT 0;
ALTER TABLE keyframes ADD COLUMN sensor_y REAL NOT NULL DEFAULT 0;
ALTER TABLE keyframes ADD COLUMN sensor_theta REAL NOT NULL DEFAULT 0;
)sql";

constexpr Migration kMigrations[] = {
    {1, kSchemaV1}, {2, kSchemaV2}, {3, kSchemaV3}, {4, kSchemaV4}, {5, kSchemaV5},
};

// The ASCII of "CaRt" (MBTiles marks its files with 'MPBX' the same way).
constexpr Schema kMissionStoreSchema{0x43615274, kMigrations};

// Runs one step and its user_version update in one transaction.
Status ApplyStep(Db& db, int32_t application_id, const Migration& step) {
  const std::string what = "schema migration to version " + std::to_string(step.version);
  // IMMEDIATE takes the write lock first, so that two processes opening a new
  // file at once do not both run the step: the second one sees the version.
  CARTO_RETURN_IF_ERROR(db.Exec("BEGIN IMMEDIATE", what));
  Status status = [&]() -> Status {
    auto version = db.QueryInt("PRAGMA user_version", what);
    if (!version.ok()) return version.status();
    if (*version >= step.version) return Status::Ok();
    CARTO_RETURN_IF_ERROR(db.Exec(step.sql, what));
    const std::string stamp = "PRAGMA application_id = " + std::to_string(application_id) +
                              "; PRAGMA user_version = " + std::to_string(step.version);
    return db.Exec(stamp.c_str(), what);
  }();
  if (status.ok()) status = db.Exec("COMMIT", what);
  if (!status.ok()) (void)db.Exec("ROLLBACK", what);
  return status;
}

}  // namespace

const Schema& MissionStoreSchema() { return kMissionStoreSchema; }

Status Migrate(Db& db, const Schema& schema) {
  const std::span<const Migration> steps = schema.steps;
  for (size_t i = 0; i < steps.size(); ++i)
    CARTO_CHECK(steps[i].version == static_cast<int>(i) + 1);
  const int latest = steps.empty() ? 0 : steps.back().version;
  const std::string& path = db.path();

  // The first read of the file: a file that is not a database fails here.
  auto application_id = db.QueryInt("PRAGMA application_id", "cannot read the database header");
  if (!application_id.ok()) return application_id.status();
  auto version = db.QueryInt("PRAGMA user_version", "cannot read the schema version");
  if (!version.ok()) return version.status();
  auto objects = db.QueryInt("SELECT count(*) FROM sqlite_schema", "cannot read the schema");
  if (!objects.ok()) return objects.status();

  // Every step sets the application id, so a database without it that has tables
  // or a version belongs to someone else: do not write into it.
  const bool ours = *application_id == schema.application_id;
  const bool empty = *objects == 0 && *version == 0;
  if (!ours && (*application_id != 0 || !empty)) {
    return FailedPreconditionError(path + ": an SQLite database of another application (" +
                                   "application_id " + std::to_string(*application_id) +
                                   ", user_version " + std::to_string(*version) +
                                   "), not a Cart-O-matic mission store");
  }
  if (*version > latest) {
    return FailedPreconditionError(path + ": schema version " + std::to_string(*version) +
                                   " is newer than this build's " + std::to_string(latest) +
                                   " (written by a newer gcs-server; open it with that one)");
  }
  for (const Migration& step : steps) {
    if (step.version > *version) {
      CARTO_RETURN_IF_ERROR(ApplyStep(db, schema.application_id, step));
    }
  }
  return Status::Ok();
}

}  // namespace cartomatic::gcs::internal
