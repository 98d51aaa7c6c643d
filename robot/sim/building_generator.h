// A synthetic office floor for tests, benchmarks and demos: rooms on both sides
// of a long corridor, each with one door into it — the paper's planning
// benchmark environment ("14 rooms along a corridor in a 1 million pixels
// image", §IV). Pure and seeded: the same options give the same building.
#ifndef CARTOMATIC_ROBOT_SIM_BUILDING_GENERATOR_H_
#define CARTOMATIC_ROBOT_SIM_BUILDING_GENERATOR_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "shared/core/grid2d.h"

namespace cartomatic::sim {

struct BuildingOptions {
  uint64_t seed = 1;            // Room widths, depths and door positions.
  int rooms = 14;               // Split over both sides (the odd one on the north side).
  double resolution = 0.03;     // m/cell: 60 x 16 m gives the paper's ~1 Mpx.
  double length = 60.0;         // Inner length of the corridor (m).
  double corridor_width = 2.4;  // Inner width of the corridor (m).
  double min_room_depth = 4.5;  // Rooms reach this far from the corridor at least (m) ...
  double max_room_depth = 6.0;  // ... and at most (m).
  double min_room_width = 4.0;  // Narrowest room along the corridor (m).
  double door_width = 0.9;      // Standard office door (m).
  double door_inset = 0.3;      // Door kept this far from the room's side walls (m).
  int wall_cells = 5;           // Wall thickness in cells (0.15 m); 1 = one-pixel walls.
  double margin = 0.3;          // Unknown border around the building (m).
};

struct Building {
  Grid2D<uint8_t> occupancy;                  // 0 free, 100 wall, 255 outside (unknown).
  Eigen::Vector2d start;                      // In the corridor, 1.5 m from its west end.
  std::vector<Eigen::Vector2d> room_centres;  // One per room, west to east, south side first.
  // Interiors in world coordinates (m), for the 3D world (world3d_catalogue.h).
  std::vector<Eigen::AlignedBox2d> rooms;  // Same order as room_centres.
  std::vector<Eigen::AlignedBox2d> doors;  // One per room, same order: the opening in its wall.
  Eigen::AlignedBox2d corridor;
};

// REQUIRES: rooms >= 1 and the rooms fit (length >= rooms per side x min_room_width).
Building GenerateBuilding(const BuildingOptions& options);

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_BUILDING_GENERATOR_H_
