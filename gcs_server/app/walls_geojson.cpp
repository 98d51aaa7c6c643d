#include "gcs_server/app/walls_geojson.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

double Round(double v, double step) { return std::round(v / step) * step; }

}  // namespace

std::string WallsGeoJson(const mapping::WallsResult& walls) {
  json features = json::array();
  for (const mapping::Wall& w : walls.walls) {
    features.push_back(
        {{"type", "Feature"},
         {"geometry",
          {{"type", "LineString"},
           {"coordinates",
            json::array({json::array({Round(w.a.x(), 0.001), Round(w.a.y(), 0.001)}),
                         json::array({Round(w.b.x(), 0.001), Round(w.b.y(), 0.001)})})}}},
         {"properties",
          {{"id", w.id},
           {"type", w.type},
           {"confidence", Round(w.confidence, 0.001)},
           {"length_m", Round(w.length(), 0.001)},
           {"offset_sigma_m", Round(w.offset_sigma, 0.0001)},
           {"angle_sigma_rad", Round(w.angle_sigma, 0.0001)},
           {"robots", w.robots},
           {"observations", w.observations},
           {"remission", Round(w.remission, 0.001)},
           {"pass_fraction", Round(w.pass_fraction, 0.001)}}}});
  }
  return json{{"type", "FeatureCollection"}, {"frame", kWallsFrame}, {"features", features}}.dump();
}

Result<std::string> ExportWallsGeoJson(MissionSource& source) {
  Result<std::shared_ptr<const MissionWalls>> walls = source.station().Walls(source.mission().id);
  if (!walls.ok()) return walls.status();
  return WallsGeoJson((*walls)->result);
}

}  // namespace cartomatic::gcs
