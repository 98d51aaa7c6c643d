// walls.geojson (issue 15 §2–4, docs/api.md "walls.geojson"): the station's
// walls as a GeoJSON FeatureCollection (RFC 7946) in the mission frame.
#ifndef CARTOMATIC_GCS_SERVER_APP_WALLS_GEOJSON_H_
#define CARTOMATIC_GCS_SERVER_APP_WALLS_GEOJSON_H_

#include <string>

#include "gcs_server/app/mission_exports.h"
#include "shared/mapping/walls.h"

namespace cartomatic::gcs {

// The member that says which frame the coordinates are in (GeoJSON's default
// is WGS 84; RFC 7946 §4 lets producers and consumers agree on another).
inline constexpr const char* kWallsFrame = "cartomatic mission frame, metres (not WGS 84)";

// {"type": "FeatureCollection", "frame": kWallsFrame, "features": [...]}, one
// Feature per wall: geometry LineString [[x0, y0], [x1, y1]] (m, 3 decimals),
// properties {id, type, confidence, length_m, offset_sigma_m,
// angle_sigma_rad, robots, observations}.
std::string WallsGeoJson(const mapping::WallsResult& walls);

Result<std::string> ExportWallsGeoJson(MissionSource& source);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_WALLS_GEOJSON_H_
