// The read queries of the SQLite mission store (see sqlite_reads.h).
#include "gcs_server/storage/sqlite_reads.h"

#include <sqlite3.h>

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gcs_server/storage/sqlite_rows.h"
#include "gcs_server/storage/zlib_codec.h"

namespace cartomatic::gcs::internal {
template <typename Bind>
Result<std::vector<TileRow>> SqliteReads::QueryTiles(const char* latest_cte, int64_t mission,
                                                     std::string_view layer, Bind&& bind) const {
  // CROSS JOIN keeps `latest` the outer loop: only the winning versions'
  // rows, and BLOBs, are read, each by primary key.
  static constexpr const char* kRows =
      "SELECT m.level, m.tx, m.ty, m.version, m.t, m.resolution, m.data"
      " FROM latest CROSS JOIN map_tiles AS m ON m.mission = ?1 AND m.layer = ?2"
      "  AND m.level = latest.level AND m.tx = latest.tx AND m.ty = latest.ty"
      "  AND m.version = latest.version"
      " ORDER BY m.version, m.level, m.tx, m.ty";
  auto lease = readers_->Acquire();
  Db& db = *lease;
  ReadTransaction txn(db);  // The count and the rows from one snapshot.
  CARTO_RETURN_IF_ERROR(txn.Begin());
  auto prepare = [&](const char* select) -> Result<Stmt> {
    const std::string sql = std::string(latest_cte) + select;
    auto s = Stmt::Prepare(db, sql.c_str());
    if (!s.ok()) return s.status();
    s->Bind(1, mission);
    s->Bind(2, layer);
    bind(*s);
    return s;
  };
  auto count = prepare("SELECT count(*) FROM latest");
  if (!count.ok()) return count.status();
  const int rc = count->Step();
  if (rc != SQLITE_ROW) return db.LastError(rc, "count tiles");
  std::vector<TileRow> out;
  out.reserve(static_cast<size_t>(count->Int(0)));
  auto s = prepare(kRows);
  if (!s.ok()) return s.status();
  internal::ZlibDecompressor inflater;
  CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read tiles", [&](const Stmt& row) -> Status {
    TileRow& t = out.emplace_back();  // Filled in place: no 4 KB copy.
    t.mission = mission;
    t.layer = std::string(layer);
    t.level = static_cast<int>(row.Int(0));
    t.tx = static_cast<int>(row.Int(1));
    t.ty = static_cast<int>(row.Int(2));
    t.version = FromSql(row.Int(3));
    t.t = row.Double(4);
    t.resolution = row.Double(5);
    Status inflated = inflater.Decompress(row.Blob(6), t.cells);
    if (!inflated.ok()) return inflated.WithContext(path_ + ": " + Describe(t) + ": data");
    return Status::Ok();
  }));
  return out;
}
Result<std::vector<MissionRow>> SqliteReads::ListMissions() const {
  auto lease = readers_->Acquire();
  Db& db = *lease;
  ReadTransaction txn(db);
  CARTO_RETURN_IF_ERROR(txn.Begin());
  std::vector<MissionRow> missions;
  std::map<int64_t, size_t> index;
  {
    const std::string sql =
        std::string("SELECT ") + kMissionColumns + " FROM missions ORDER BY id DESC";
    auto s = Stmt::Prepare(db, sql.c_str());
    if (!s.ok()) return s.status();
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "list missions", [&](const Stmt& row) {
      index[row.Int(0)] = missions.size();
      missions.push_back(ReadMission(row));
      return Status::Ok();
    }));
  }
  auto s =
      Stmt::Prepare(db, "SELECT mission, robot FROM mission_robots ORDER BY mission, position");
  if (!s.ok()) return s.status();
  CARTO_RETURN_IF_ERROR(ForEachRow(*s, "list mission robots", [&](const Stmt& row) {
    auto it = index.find(row.Int(0));
    if (it != index.end()) missions[it->second].robots.push_back(static_cast<int>(row.Int(1)));
    return Status::Ok();
  }));
  return missions;
}

Result<MissionRow> SqliteReads::GetMission(int64_t id) const {
  auto lease = readers_->Acquire();
  Db& db = *lease;
  ReadTransaction txn(db);
  CARTO_RETURN_IF_ERROR(txn.Begin());
  std::optional<MissionRow> mission;
  {
    const std::string sql =
        std::string("SELECT ") + kMissionColumns + " FROM missions WHERE id = ?1";
    auto s = Stmt::Prepare(db, sql.c_str());
    if (!s.ok()) return s.status();
    s->Bind(1, id);
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "get mission", [&](const Stmt& row) {
      mission = ReadMission(row);
      return Status::Ok();
    }));
  }
  if (!mission) return NotFoundError(path_ + ": no mission " + std::to_string(id));
  auto s =
      Stmt::Prepare(db, "SELECT robot FROM mission_robots WHERE mission = ?1 ORDER BY position");
  if (!s.ok()) return s.status();
  s->Bind(1, id);
  CARTO_RETURN_IF_ERROR(ForEachRow(*s, "get mission robots", [&](const Stmt& row) {
    mission->robots.push_back(static_cast<int>(row.Int(0)));
    return Status::Ok();
  }));
  return std::move(*mission);
}

Result<std::vector<TileRow>> SqliteReads::LatestTiles(int64_t mission, std::string_view layer,
                                                      std::optional<double> until) const {
  // The per-tile MAX(version) runs on map_tiles_by_tile_time alone (t is in
  // it). Without `until` the bound is +infinity, which every finite t
  // satisfies.
  static constexpr const char* kLatest =
      "WITH latest AS ("
      "  SELECT level, tx, ty, MAX(version) AS version FROM map_tiles"
      "  WHERE mission = ?1 AND layer = ?2 AND t <= ?3 GROUP BY level, tx, ty) ";
  return QueryTiles(kLatest, mission, layer, [&](Stmt& s) {
    s.Bind(3, until.value_or(std::numeric_limits<double>::infinity()));
  });
}

Result<std::vector<TileRow>> SqliteReads::TilesSince(int64_t mission, std::string_view layer,
                                                     uint64_t since) const {
  // A resuming client asks for the few versions above the one it has: a
  // range scan of map_tiles_by_version, not a scan of the whole layer (the
  // planner, without statistics, would pick map_tiles_by_tile_time for the
  // GROUP BY). A tile with any version above `since` has its latest there.
  static constexpr const char* kLatest =
      "WITH latest AS ("
      "  SELECT level, tx, ty, MAX(version) AS version"
      "  FROM map_tiles INDEXED BY map_tiles_by_version"
      "  WHERE mission = ?1 AND layer = ?2 AND version > ?3 GROUP BY level, tx, ty) ";
  return QueryTiles(kLatest, mission, layer, [&](Stmt& s) { s.Bind(3, ToSql(since)); });
}

Result<std::vector<KeyframeRow>> SqliteReads::Keyframes(int64_t mission,
                                                        std::optional<int> robot) const {
  auto lease = readers_->Acquire();
  Db& db = *lease;
  auto s = Stmt::Prepare(
      db,
      "SELECT robot, seq, t, x, y, theta, angle_min, angle_increment, range_min, range_max, "
      "beams, ranges, intensities, sensor_x, sensor_y, sensor_theta FROM keyframes WHERE mission = "
      "?1 AND (?2 IS NULL OR robot = ?2) "
      "ORDER BY robot, seq");
  if (!s.ok()) return s.status();
  s->Bind(1, mission);
  s->Bind(2, robot ? std::optional<int64_t>(*robot) : std::nullopt);
  std::vector<KeyframeRow> out;
  internal::ZlibDecompressor inflater;
  CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read keyframes", [&](const Stmt& row) -> Status {
    KeyframeRow k;
    k.mission = mission;
    k.robot = static_cast<int>(row.Int(0));
    k.seq = static_cast<uint32_t>(row.Int(1));
    k.t = row.Double(2);
    k.pose = Pose2(row.Double(3), row.Double(4), row.Double(5));
    k.angle_min = row.Double(6);
    k.angle_increment = row.Double(7);
    k.range_min = static_cast<float>(row.Double(8));
    k.range_max = static_cast<float>(row.Double(9));
    k.sensor_in_robot = Pose2(row.Double(13), row.Double(14), row.Double(15));
    const int64_t beams = row.Int(10);
    if (beams < 0 || beams > (int64_t{1} << 24)) {
      return DataLossError(path_ + ": " + Describe(k) + ": implausible beam count " +
                           std::to_string(beams));
    }
    std::vector<uint8_t> bytes(2 * static_cast<size_t>(beams));
    Status inflated = inflater.Decompress(row.Blob(11), bytes);
    if (!inflated.ok()) return inflated.WithContext(path_ + ": " + Describe(k) + ": ranges");
    k.ranges_mm = internal::RangesFromLittleEndian(bytes);
    if (!row.IsNull(12)) {
      k.intensities.resize(static_cast<size_t>(beams));
      Status codes = inflater.Decompress(row.Blob(12), k.intensities);
      if (!codes.ok()) return codes.WithContext(path_ + ": " + Describe(k) + ": intensities");
    }
    out.push_back(std::move(k));
    return Status::Ok();
  }));
  return out;
}

Result<std::vector<EventRow>> SqliteReads::Events(int64_t mission) const {
  auto lease = readers_->Acquire();
  Db& db = *lease;
  auto s = Stmt::Prepare(db,
                         "SELECT id, wall_ms, t, kind, severity, robot, who, message FROM events "
                         "WHERE mission = ?1 ORDER BY id");
  if (!s.ok()) return s.status();
  s->Bind(1, mission);
  std::vector<EventRow> out;
  CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read events", [&](const Stmt& row) {
    EventRow e;
    e.id = row.Int(0);
    e.mission = mission;
    e.wall_ms = row.Int(1);
    e.t = row.Double(2);
    e.kind = row.Text(3);
    e.severity = row.Text(4);
    if (!row.IsNull(5)) e.robot = static_cast<int>(row.Int(5));
    e.who = row.Text(6);
    e.message = row.Text(7);
    out.push_back(std::move(e));
    return Status::Ok();
  }));
  return out;
}

Result<std::vector<PoseRow>> SqliteReads::Poses(int64_t mission) const {
  auto lease = readers_->Acquire();
  Db& db = *lease;
  // rowid breaks ties in append order, as the memory store's stable sort.
  auto s = Stmt::Prepare(db,
                         "SELECT robot, t, x, y, theta, mode FROM poses WHERE mission = ?1 "
                         "ORDER BY robot, t, rowid");
  if (!s.ok()) return s.status();
  s->Bind(1, mission);
  std::vector<PoseRow> out;
  CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read poses", [&](const Stmt& row) {
    PoseRow p;
    p.mission = mission;
    p.robot = static_cast<int>(row.Int(0));
    p.t = row.Double(1);
    p.pose = Pose2(row.Double(2), row.Double(3), row.Double(4));
    const std::string mode = row.Text(5);
    const std::optional<RobotMode> parsed = RobotModeFromName(mode);
    if (!parsed) {
      return DataLossError("poses of mission " + std::to_string(mission) + ", robot " +
                           std::to_string(p.robot) + ": unknown mode '" + mode + "'");
    }
    p.mode = *parsed;
    out.push_back(std::move(p));
    return Status::Ok();
  }));
  return out;
}

Result<std::vector<CoverageRow>> SqliteReads::Coverage(int64_t mission) const {
  auto lease = readers_->Acquire();
  Db& db = *lease;
  auto s = Stmt::Prepare(db,
                         "SELECT t, elapsed_s, explored_m2, fraction FROM coverage "
                         "WHERE mission = ?1 ORDER BY t, rowid");
  if (!s.ok()) return s.status();
  s->Bind(1, mission);
  std::vector<CoverageRow> out;
  CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read coverage", [&](const Stmt& row) {
    CoverageRow c;
    c.mission = mission;
    c.t = row.Double(0);
    c.elapsed_s = row.Double(1);
    c.explored_m2 = row.Double(2);
    c.fraction = row.OptionalDouble(3);
    out.push_back(c);
    return Status::Ok();
  }));
  return out;
}

Result<std::vector<RgbdKeyframeRow>> SqliteReads::RgbdKeyframes(int64_t mission) const {
  auto lease = readers_->Acquire();
  Db& db = *lease;
  auto s = Stmt::Prepare(
      db,
      "SELECT robot, seq, t, x, y, theta, camera, lidar_seq, width, height, fx, fy, cx, cy, "
      "depth_min, depth_max, has_rgb, data FROM rgbd_keyframes WHERE mission = ?1 "
      "ORDER BY robot, seq, t");
  if (!s.ok()) return s.status();
  s->Bind(1, mission);
  std::vector<RgbdKeyframeRow> out;
  internal::ZlibDecompressor inflater;
  std::vector<uint8_t> bytes;
  CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read RGB-D keyframes", [&](const Stmt& row) -> Status {
    RgbdKeyframeRow& k = out.emplace_back();
    k.mission = mission;
    k.robot = static_cast<int>(row.Int(0));
    k.seq = static_cast<uint32_t>(row.Int(1));
    k.t = row.Double(2);
    k.pose = Pose2(row.Double(3), row.Double(4), row.Double(5));
    auto camera = CameraFromLittleEndian(row.Blob(6));
    if (!camera.ok()) return camera.status().WithContext(path_ + ": " + Describe(k));
    k.camera_in_robot = *camera;
    k.lidar_keyframe_seq = static_cast<uint32_t>(row.Int(7));
    const int64_t width = row.Int(8);
    const int64_t height = row.Int(9);
    if (width <= 0 || height <= 0 || width > 4096 || height > 4096) {
      return DataLossError(path_ + ": " + Describe(k) + ": implausible image size " +
                           std::to_string(width) + " x " + std::to_string(height));
    }
    k.width = static_cast<int>(width);
    k.height = static_cast<int>(height);
    k.fx = row.Double(10);
    k.fy = row.Double(11);
    k.cx = row.Double(12);
    k.cy = row.Double(13);
    k.depth_min = row.Double(14);
    k.depth_max = row.Double(15);
    const bool has_rgb = row.Int(16) != 0;
    bytes.resize(RgbdPixelBytes(static_cast<size_t>(width * height), has_rgb));
    Status inflated = inflater.Decompress(row.Blob(17), bytes);
    if (!inflated.ok()) return inflated.WithContext(path_ + ": " + Describe(k) + ": data");
    RgbdPixelsFromBytes(bytes, has_rgb, &k);
    return Status::Ok();
  }));
  return out;
}

}  // namespace cartomatic::gcs::internal
