#include "gcs_server/station/store_rows.h"

#include <algorithm>
#include <chrono>

#include "shared/core/map_tiles.h"
#include "shared/core/range_encoding.h"
#include "shared/core/remission.h"
#include "shared/mapping/grid_tiles.h"

namespace cartomatic::gcs {
namespace {

std::optional<double> SecondsOf(const std::optional<Time>& t) {
  if (!t) return std::nullopt;
  return ToSeconds(*t);
}

std::optional<Time> TimeOf(const std::optional<double>& seconds) {
  if (!seconds) return std::nullopt;
  return TimeOfSeconds(*seconds);
}

}  // namespace

std::string RobotLayer(int robot) { return "robot/" + std::to_string(robot); }

Time TimeOfSeconds(double seconds) {
  return Time(std::chrono::round<Duration>(std::chrono::duration<double>(seconds)));
}

int64_t UnixMillis(Time wall) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(wall.time_since_epoch()).count();
}

Result<MissionInfo> MissionOfRow(const MissionRow& row) {
  const std::string where = "mission " + std::to_string(row.id) + ": ";
  MissionInfo m;
  m.id = row.id;
  const std::optional<MissionState> state = MissionStateFromName(row.state);
  if (!state) return DataLossError(where + "field 'state': unknown '" + row.state + "'");
  m.state = *state;
  if (row.end_reason) {
    m.end = MissionEndFromName(*row.end_reason);
    if (!m.end)
      return DataLossError(where + "field 'end_reason': unknown '" + *row.end_reason + "'");
  }
  m.robots = row.robots;
  m.time_limit = TimeOfSeconds(row.time_limit_s).time_since_epoch();
  m.strategy = row.strategy;
  m.created = Time(std::chrono::milliseconds(row.created_wall_ms));
  m.started = TimeOf(row.started_t);
  m.ended = TimeOf(row.ended_t);
  if (m.started && m.ended) m.elapsed = std::max(Duration::zero(), *m.ended - *m.started);
  m.explored_m2 = row.explored_m2;
  m.coverage = row.coverage;
  m.adopted = TimeOf(row.adopted_t);
  return m;
}

MissionRow RowOfMission(const MissionInfo& m) {
  MissionRow row;
  row.id = m.id;
  row.state = std::string(MissionStateName(m.state));
  row.robots = m.robots;
  row.time_limit_s = ToSeconds(m.time_limit);
  row.strategy = m.strategy;
  row.created_wall_ms = UnixMillis(m.created);
  row.started_t = SecondsOf(m.started);
  row.ended_t = SecondsOf(m.ended);
  if (m.end) row.end_reason = std::string(MissionEndName(*m.end));
  row.explored_m2 = m.explored_m2;
  row.coverage = m.coverage;
  row.adopted_t = SecondsOf(m.adopted);
  return row;
}

KeyframeRow RowOfKeyframe(int64_t mission, int robot, const Keyframe& keyframe) {
  const LaserScan& scan = keyframe.scan;
  KeyframeRow row;
  row.mission = mission;
  row.robot = robot;
  row.seq = keyframe.seq;
  row.t = ToSeconds(keyframe.stamp);
  row.pose = keyframe.pose;
  row.sensor_in_robot = keyframe.sensor_in_robot;
  row.angle_min = scan.angle_min;
  row.angle_increment = scan.angle_increment;
  row.range_min = static_cast<float>(scan.range_min);
  row.range_max = static_cast<float>(scan.range_max);
  row.ranges_mm.reserve(scan.ranges.size());
  for (float r : scan.ranges) {
    row.ranges_mm.push_back(EncodeRangeMm(r, scan.range_min, scan.range_max));
  }
  row.intensities.reserve(scan.intensities.size());
  for (float i : scan.intensities) row.intensities.push_back(EncodeIntensity(i));
  return row;
}

Keyframe KeyframeOfRow(const KeyframeRow& row) {
  Keyframe k;
  k.seq = row.seq;
  k.stamp = TimeOfSeconds(row.t);
  k.pose = row.pose;
  k.sensor_in_robot = row.sensor_in_robot;
  LaserScan& scan = k.scan;
  scan.stamp = k.stamp;
  scan.angle_min = row.angle_min;
  scan.angle_increment = row.angle_increment;
  scan.range_min = row.range_min;
  scan.range_max = row.range_max;
  scan.ranges.reserve(row.ranges_mm.size());
  for (uint16_t mm : row.ranges_mm) scan.ranges.push_back(DecodeRangeMm(mm, row.range_max));
  if (row.intensities.size() == row.ranges_mm.size()) {
    scan.intensities.reserve(row.intensities.size());
    for (uint8_t c : row.intensities) scan.intensities.push_back(DecodeIntensity(c));
  }
  return k;
}

RgbdKeyframeRow RowOfRgbdKeyframe(int64_t mission, int robot, const RgbdKeyframe& k) {
  RgbdKeyframeRow r;
  r.mission = mission;
  r.robot = robot;
  r.seq = k.seq;
  r.t = ToSeconds(k.frame.stamp);
  r.pose = k.pose;
  const Eigen::Matrix<double, 3, 4> m = k.camera_in_robot.matrix().topRows<3>();
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) r.camera_in_robot[4 * row + col] = m(row, col);
  }
  r.lidar_keyframe_seq = k.lidar_keyframe_seq;
  const CameraIntrinsics& in = k.frame.intrinsics;
  r.width = in.width;
  r.height = in.height;
  r.fx = in.fx;
  r.fy = in.fy;
  r.cx = in.cx;
  r.cy = in.cy;
  r.depth_min = k.frame.depth_min;
  r.depth_max = k.frame.depth_max;
  r.depth_mm = k.frame.depth_mm;
  r.rgb = k.frame.rgb;
  return r;
}

Result<RgbdKeyframe> RgbdKeyframeOfRow(const RgbdKeyframeRow& r) {
  RgbdKeyframe k;
  k.seq = r.seq;
  k.pose = r.pose;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) m(row, col) = r.camera_in_robot[4 * row + col];
  }
  k.camera_in_robot = Eigen::Isometry3d(m);
  k.lidar_keyframe_seq = r.lidar_keyframe_seq;
  k.frame.stamp = TimeOfSeconds(r.t);
  k.frame.intrinsics = CameraIntrinsics{r.width, r.height, r.fx, r.fy, r.cx, r.cy};
  k.frame.depth_min = r.depth_min;
  k.frame.depth_max = r.depth_max;
  k.frame.depth_mm = r.depth_mm;
  k.frame.rgb = r.rgb;
  if (Status s = k.frame.Validate(); !s.ok()) {
    return DataLossError("stored RGB-D keyframe " + std::to_string(r.seq) + " of robot " +
                         std::to_string(r.robot) + " (mission " + std::to_string(r.mission) +
                         "): " + s.message());
  }
  return k;
}

mapping::VersionedTile TileOfRow(const TileRow& r) {
  mapping::VersionedTile v;
  v.tile.key = {r.tx, r.ty};
  v.tile.level = r.level;
  v.tile.version = r.version;
  v.tile.resolution = r.resolution;
  v.tile.cells = r.cells;
  v.t = r.t;
  return v;
}

TileRow RowOfTile(int64_t mission, std::string layer, const mapping::VersionedTile& v) {
  return TileRow{.mission = mission,
                 .layer = std::move(layer),
                 .level = v.tile.level,
                 .tx = v.tile.key.tx,
                 .ty = v.tile.key.ty,
                 .version = v.tile.version,
                 .t = v.t,
                 .resolution = v.tile.resolution,
                 .cells = v.tile.cells};
}

Grid2D<uint8_t> MosaicOfTileRows(const std::vector<TileRow>& rows) {
  CARTO_CHECK(!rows.empty());  // A mosaic of no tile has no resolution.
  std::vector<MapTile> tiles;
  tiles.reserve(rows.size());
  for (const TileRow& t : rows) tiles.push_back(TileOfRow(t).tile);
  return mapping::MosaicTiles(tiles, rows.front().resolution);
}

}  // namespace cartomatic::gcs
