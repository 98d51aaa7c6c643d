// A mission's downloads (docs/api.md "Downloads"): one function per file,
// each made from what the station holds about the mission, and the table that
// names them. A new map product (map3d.ply, topology.json, walls.geojson,
// objects.json) is one more function here and one more row in the table; the
// bundle picks it up from the table. The station only supplies the data
// (GroundStation::MissionMap, Poses, ...); the encoders are shared/io's.
#ifndef CARTOMATIC_GCS_SERVER_APP_MISSION_EXPORTS_H_
#define CARTOMATIC_GCS_SERVER_APP_MISSION_EXPORTS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/mission_store.h"
#include "gcs_server/station/station_types.h"
#include "shared/core/grid2d.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {

// What a mission's files are made of, read from the station on first use and
// kept for the rest of one download (the bundle reads each input once).
// Not thread-safe: one per download.
class MissionSource {
 public:
  // `station` is borrowed and must outlive this.
  MissionSource(const GroundStation& station, MissionInfo mission);

  const MissionInfo& mission() const { return mission_; }
  const GroundStation& station() const;  // For inputs read once (the 3D map).
  Time now() const { return now_; }      // The station clock when the download began.
  const Result<Grid2D<uint8_t>>& map();
  const Result<std::vector<PoseRow>>& poses();
  const Result<std::vector<CoverageRow>>& coverage();
  const Result<std::vector<EventRow>>& events();
  // Issue 16 §4: one snapshot of the fused objects for objects.json and its crops.
  const Result<ObjectsSnapshot>& objects();

 private:
  const GroundStation& station_;
  MissionInfo mission_;
  Time now_;
  std::optional<Result<Grid2D<uint8_t>>> map_;
  std::optional<Result<std::vector<PoseRow>>> poses_;
  std::optional<Result<std::vector<CoverageRow>>> coverage_;
  std::optional<Result<std::vector<EventRow>>> events_;
  std::optional<Result<ObjectsSnapshot>> objects_;  // Issue 16 §4.
};

// The files. Map files: kNotFound while the mission has no map.
Result<std::string> ExportMapPgm(MissionSource& source);            // ROS map_server PGM (P5).
Result<std::string> ExportMapYaml(MissionSource& source);           // Its YAML (image: map.pgm).
Result<std::string> ExportMapPng(MissionSource& source);            // The same map, 8-bit grey.
Result<std::string> ExportTrajectoriesJson(MissionSource& source);  // [t, x, y, theta] per robot.
Result<std::string> ExportCoverageJson(MissionSource& source);      // [t, explored_m2, fraction].
Result<std::string> ExportEventsJson(MissionSource& source);        // {"events": [Event...]}.
Result<std::string> ExportMissionJson(MissionSource& source);       // The Mission, indented.
// The coloured 3D map (issue 14 §4): binary little-endian PLY, float x y z,
// uchar red green blue; map3d.ply has each voxel's mean point (three.js's
// PLYLoader, MeshLab), map3d_voxels.ply the voxel centres (the voxel map, in
// the same viewers). At most StationMap3dOptions::max_points. kNotFound
// without RGB-D data. Available during the mission.
Result<std::string> ExportMap3dPly(MissionSource& source);
Result<std::string> ExportMap3dVoxelsPly(MissionSource& source);
// The rooms, corridors, doors and graph (issue 15 §3–4, topology_export.h):
// kNotFound while the mission has no map. Available during the mission.
Result<std::string> ExportTopologyJson(MissionSource& source);
// Every file of the table marked for the bundle, under "mission-<id>/";
// optional ones (the maps) are left out while their input is missing.
Result<std::string> ExportBundleZip(MissionSource& source);

struct MissionExport {
  enum class InBundle { kNo, kRequired, kIfAvailable };
  std::string_view name;         // In the URL (/api/v1/missions/{id}/<name>) and the bundle.
  std::string_view file_suffix;  // Its download is "mission-<id>" + this.
  std::string_view media_type;   // Content-Type.
  Result<std::string> (*make)(MissionSource& source);
  InBundle in_bundle;
  bool download = true;  // Also a download of its own (mission.json is only in the bundle).
};
// In bundle order.
const std::vector<MissionExport>& MissionExports();

// One downloadable file.
struct MissionFile {
  std::string filename;  // "mission-<id>-map.pgm"; the bundle is "mission-<id>.zip".
  std::string media_type;
  std::string body;
};
// The file `name` of mission `mission`. Errors: kNotFound for an unknown
// mission (first) or name, and those of the file's inputs.
Result<MissionFile> ExportMissionFile(const GroundStation& station, int64_t mission,
                                      std::string_view name);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_MISSION_EXPORTS_H_
