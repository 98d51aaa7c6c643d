// Loading a floor plan for the tools: a ROS map YAML, or a generated building.
#ifndef CARTOMATIC_ROBOT_APPS_MAP_LOADING_H_
#define CARTOMATIC_ROBOT_APPS_MAP_LOADING_H_

#include <cstdint>
#include <string>

#include "shared/core/grid2d.h"
#include "shared/core/status.h"

namespace cartomatic::apps {

// Occupancy (core encoding) of a ROS map YAML, with the message naming the file on error.
Result<Grid2D<uint8_t>> LoadOccupancy(const std::string& yaml_path);

// Free / occupied / unknown cell counts of an occupancy grid (core encoding:
// <= 25 free, >= 65 occupied, like the map writer; 255 and in-between unknown).
struct CellCounts {
  int64_t free = 0;
  int64_t occupied = 0;
  int64_t unknown = 0;
};
CellCounts CountCells(const Grid2D<uint8_t>& occupancy);

}  // namespace cartomatic::apps

#endif  // CARTOMATIC_ROBOT_APPS_MAP_LOADING_H_
