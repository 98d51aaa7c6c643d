#include "gcs_server/app/mission_exports.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "gcs_server/app/mission_mcap.h"
#include "gcs_server/app/objects_export.h"
#include "gcs_server/app/topology_export.h"  // Issue 15 §3–4.
#include "gcs_server/app/walls_geojson.h"
#include "gcs_server/http/json_views.h"
#include "gcs_server/station/store_rows.h"
#include "shared/io/ply_writer.h"
#include "shared/io/ros_map.h"
#include "shared/io/zip_archive.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

std::string Base(int64_t mission) { return "mission-" + std::to_string(mission); }

// Robots' strings (details, messages) are not trusted to be UTF-8: replaced, never thrown.
std::string Text(const json& value, int indent = -1) {
  return value.dump(indent, ' ', false, json::error_handler_t::replace);
}

Result<io::EncodedRosMap> RosMap(MissionSource& source) {
  const Result<Grid2D<uint8_t>>& map = source.map();
  if (!map.ok()) return map.status();
  return io::EncodeRosMap("map", *map);
}

}  // namespace

MissionSource::MissionSource(const GroundStation& station, MissionInfo mission)
    : station_(station), mission_(std::move(mission)), now_(station.Now()) {}

const GroundStation& MissionSource::station() const { return station_; }

const Result<Grid2D<uint8_t>>& MissionSource::map() {
  if (!map_) map_.emplace(station_.MissionMap(mission_.id));
  return *map_;
}

const Result<std::vector<PoseRow>>& MissionSource::poses() {
  if (!poses_) poses_.emplace(station_.Poses(mission_.id));
  return *poses_;
}

const Result<std::vector<CoverageRow>>& MissionSource::coverage() {
  if (!coverage_) coverage_.emplace(station_.CoverageSamples(mission_.id));
  return *coverage_;
}

const Result<std::vector<EventRow>>& MissionSource::events() {
  if (!events_) events_.emplace(station_.Events(mission_.id));
  return *events_;
}

const Result<ObjectsSnapshot>& MissionSource::objects() {  // Issue 16 §4.
  if (!objects_) objects_.emplace(station_.Objects(mission_.id));
  return *objects_;
}

Result<std::string> ExportMapPgm(MissionSource& source) {
  Result<io::EncodedRosMap> ros = RosMap(source);
  if (!ros.ok()) return ros.status();
  return std::move(ros->pgm);
}

Result<std::string> ExportMapYaml(MissionSource& source) {
  Result<io::EncodedRosMap> ros = RosMap(source);
  if (!ros.ok()) return ros.status();
  return std::move(ros->yaml);
}

Result<std::string> ExportMapPng(MissionSource& source) {
  const Result<Grid2D<uint8_t>>& map = source.map();
  if (!map.ok()) return map.status();
  return io::EncodePng(*map);
}

Result<std::string> ExportTrajectoriesJson(MissionSource& source) {
  const Result<std::vector<PoseRow>>& poses = source.poses();
  if (!poses.ok()) return poses.status();
  json robots = json::object();
  for (const PoseRow& p : *poses) {
    robots[std::to_string(p.robot)].push_back(
        json::array({p.t, RoundTo(p.pose.x(), 0.001), RoundTo(p.pose.y(), 0.001),
                     RoundTo(p.pose.theta(), 0.001)}));
  }
  return Text(json{{"robots", robots}});
}

Result<std::string> ExportCoverageJson(MissionSource& source) {
  const Result<std::vector<CoverageRow>>& rows = source.coverage();
  if (!rows.ok()) return rows.status();
  json samples = json::array();
  for (const CoverageRow& c : *rows) {
    samples.push_back(
        json::array({c.t, c.explored_m2, c.fraction ? json(*c.fraction) : json(nullptr)}));
  }
  return Text(json{{"samples", samples}});
}

Result<std::string> ExportEventsJson(MissionSource& source) {
  const Result<std::vector<EventRow>>& rows = source.events();
  if (!rows.ok()) return rows.status();
  json list = json::array();
  for (const EventRow& e : *rows) list.push_back(EventJson(e));
  return Text(json{{"events", list}});
}

Result<std::string> ExportMissionJson(MissionSource& source) {
  return Text(MissionJson(source.mission()), 2);
}

// Issue 14 §4.
namespace {
Result<std::string> Map3dPly(MissionSource& source, mapping::ColorMap3d::PointKind kind) {
  Result<std::vector<mapping::ColorVoxelPoint>> voxels =
      source.station().Map3dPoints(source.mission().id, kind);
  if (!voxels.ok()) return voxels.status();
  std::vector<io::ColoredPoint> points;
  points.reserve(voxels->size());
  for (const mapping::ColorVoxelPoint& v : *voxels) {
    points.push_back({v.position.x(), v.position.y(), v.position.z(), v.r, v.g, v.b});
  }
  return io::EncodePly(points, io::PlyFormat::kBinaryLittleEndian);
}
}  // namespace

Result<std::string> ExportMap3dPly(MissionSource& source) {
  return Map3dPly(source, mapping::ColorMap3d::PointKind::kMean);
}

Result<std::string> ExportMap3dVoxelsPly(MissionSource& source) {
  return Map3dPly(source, mapping::ColorMap3d::PointKind::kVoxelCentre);
}

// Issue 15 §3–4: the topological map.
Result<std::string> ExportTopologyJson(MissionSource& source) {
  Result<std::shared_ptr<const TopologySnapshot>> t =
      source.station().MissionTopology(source.mission().id);
  if (!t.ok()) return t.status();
  return TopologyJson(**t);
}

Result<std::string> ExportBundleZip(MissionSource& source) {
  uint16_t dos_time = 0, dos_date = 0;
  io::DosDateTime(UnixMillis(source.now()) / 1000, &dos_time, &dos_date);
  io::ZipWriter zip(dos_time, dos_date);
  const std::string folder = Base(source.mission().id) + "/";
  for (const MissionExport& e : MissionExports()) {
    if (e.in_bundle == MissionExport::InBundle::kNo) continue;
    Result<std::string> body = e.make(source);
    if (!body.ok()) {
      if (e.in_bundle == MissionExport::InBundle::kIfAvailable) continue;
      return body.status();
    }
    CARTO_RETURN_IF_ERROR(zip.Add(folder + std::string(e.name), *body));
  }
  CARTO_RETURN_IF_ERROR(AddObjectCrops(source, folder, &zip));  // Issue 16 §4.
  return zip.Finish();
}

const std::vector<MissionExport>& MissionExports() {
  using B = MissionExport::InBundle;
  static const std::vector<MissionExport> kExports = {
      {"map.pgm", "-map.pgm", "image/x-portable-graymap", &ExportMapPgm, B::kIfAvailable},
      {"map.yaml", "-map.yaml", "application/x-yaml", &ExportMapYaml, B::kIfAvailable},
      {"map.png", "-map.png", "image/png", &ExportMapPng, B::kIfAvailable},
      {"trajectories.json", "-trajectories.json", "application/json", &ExportTrajectoriesJson,
       B::kRequired},
      {"coverage.json", "-coverage.json", "application/json", &ExportCoverageJson, B::kRequired},
      {"events.json", "-events.json", "application/json", &ExportEventsJson, B::kRequired},
      {"map3d.ply", "-map3d.ply", "application/octet-stream", &ExportMap3dPly, B::kIfAvailable},
      {"map3d_voxels.ply", "-map3d_voxels.ply", "application/octet-stream", &ExportMap3dVoxelsPly,
       B::kIfAvailable},
      {"objects.json", "-objects.json", "application/json", &ExportObjectsJson,
       B::kIfAvailable},  // Issue 16 §4.
      {"walls.geojson", "-walls.geojson", "application/geo+json", &ExportWallsGeoJson,
       B::kIfAvailable},  // Issue 15 §2.
      {"mission.json", "-mission.json", "application/json", &ExportMissionJson, B::kRequired,
       /*download=*/false},
      {"topology.json", "-topology.json", "application/json", &ExportTopologyJson, B::kIfAvailable},
      // Issue 19 §2: the mission as an MCAP recording (mission_mcap.h).
      {"mission.mcap", ".mcap", "application/octet-stream", &ExportMissionMcap, B::kIfAvailable},
      {"bundle.zip", ".zip", "application/zip", &ExportBundleZip, B::kNo},
  };
  return kExports;
}

Result<MissionFile> ExportMissionFile(const GroundStation& station, int64_t mission,
                                      std::string_view name) {
  Result<MissionInfo> info = station.Mission(mission);
  if (!info.ok()) return info.status();
  const std::vector<MissionExport>& exports = MissionExports();
  const auto it = std::find_if(exports.begin(), exports.end(), [&](const MissionExport& e) {
    return e.download && e.name == name;
  });
  if (it == exports.end() && name.starts_with("objects/")) {  // Issue 16 §4: a crop.
    MissionSource source(station, std::move(info).value());
    Result<std::string> png = ExportObjectCrop(source, name);
    if (!png.ok()) return png.status();
    std::string file(name);
    std::replace(file.begin(), file.end(), '/', '-');
    return MissionFile{Base(mission) + "-" + file, "image/png", std::move(png).value()};
  }
  if (it == exports.end()) return NotFoundError("no download named '" + std::string(name) + "'");
  MissionSource source(station, std::move(info).value());
  Result<std::string> body = it->make(source);
  if (!body.ok()) return body.status();
  return MissionFile{Base(mission) + std::string(it->file_suffix), std::string(it->media_type),
                     std::move(body).value()};
}

}  // namespace cartomatic::gcs
