#include "robot/apps/map_loading.h"

#include "shared/core/map_tiles.h"
#include "shared/io/ros_map.h"

namespace cartomatic::apps {

Result<Grid2D<uint8_t>> LoadOccupancy(const std::string& yaml_path) {
  Result<io::LoadedMap> map = io::LoadRosMap(yaml_path);
  if (!map.ok()) return map.status();
  return std::move(map->occupancy);
}

CellCounts CountCells(const Grid2D<uint8_t>& occupancy) {
  const io::WriteOptions classes;  // The same classes the map writer uses.
  CellCounts counts;
  for (uint8_t v : occupancy.data()) {
    if (v == kUnknownCell) {
      ++counts.unknown;
    } else if (v <= classes.free_max_percent) {
      ++counts.free;
    } else if (v >= classes.occupied_min_percent) {
      ++counts.occupied;
    } else {
      ++counts.unknown;
    }
  }
  return counts;
}

}  // namespace cartomatic::apps
