#include "gcs_server/app/walls_geojson.h"

#include "shared/mapping/map_products.h"

namespace cartomatic::gcs {

Result<std::string> ExportWallsGeoJson(MissionSource& source) {
  Result<std::shared_ptr<const MissionWalls>> walls = source.station().Walls(source.mission().id);
  if (!walls.ok()) return walls.status();
  return mapping::WallsGeoJson((*walls)->result);
}

}  // namespace cartomatic::gcs
