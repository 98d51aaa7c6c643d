// walls.geojson (issue 15 §2–4, docs/api.md "walls.geojson"): the station's
// walls as a GeoJSON FeatureCollection (RFC 7946) in the mission frame.
#ifndef CARTOMATIC_GCS_SERVER_APP_WALLS_GEOJSON_H_
#define CARTOMATIC_GCS_SERVER_APP_WALLS_GEOJSON_H_

#include <string>

#include "gcs_server/app/mission_exports.h"
#include "shared/mapping/map_products.h"
#include "shared/mapping/walls.h"

namespace cartomatic::gcs {

// The member that says which frame the coordinates are in
// (shared/mapping/map_products.h, the one writer of the format).
inline constexpr const char* kWallsFrame = mapping::kWallsFrame;

// The FeatureCollection of the walls (shared/mapping/map_products.h).
using mapping::WallsGeoJson;

Result<std::string> ExportWallsGeoJson(MissionSource& source);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_WALLS_GEOJSON_H_
