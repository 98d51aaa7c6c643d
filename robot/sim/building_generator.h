// A synthetic office floor for tests, benchmarks and demos: rooms on both sides
// of a long corridor, each with one door into it — the paper's planning
// benchmark environment ("14 rooms along a corridor in a 1 million pixels
// image", §IV). Pure and seeded: the same options give the same building.
//
// With wings > 1 (issue 17 §4, a whole hospital floor): that many such wings,
// each its own corridor with `rooms` rooms, stacked south to north and joined
// at both ends by a cross corridor (the "spine", corridor_width wide), so the
// corridors form loops as in a ward block. Five 120 m wings of 24 rooms give
// about 9,000 m² of floor and 120 rooms (docs/simulator.md "Generated buildings").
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
  // Open ground around the building (m, 0 = none): a building drawn with its
  // surroundings, the open, feature-poor start area of issue 13. The yard is
  // free space this wide between the building's outer walls and a perimeter
  // wall (wall_cells thick); the corridor's west end gets an entrance
  // (door_width) into it, and the start moves out into the yard.
  double yard = 0.0;
  // Parallel wings joined by the two spines (1 = the single corridor above,
  // cell for cell as before the option existed). `rooms` is per wing.
  int wings = 1;
};

struct Building {
  Grid2D<uint8_t> occupancy;  // 0 free, 100 wall, 255 outside (unknown).
  // In the corridor, 1.5 m from its west end (with several wings: the middle of
  // the middle wing's corridor); with a yard, in the yard level with the first
  // corridor, halfway between the perimeter wall and the building.
  Eigen::Vector2d start;
  std::vector<Eigen::Vector2d> room_centres;  // One per room, west to east, south side first.
  // Interiors in world coordinates (m), for the 3D world (world3d_catalogue.h).
  std::vector<Eigen::AlignedBox2d> rooms;  // Same order as room_centres.
  std::vector<Eigen::AlignedBox2d> doors;  // One per room, same order: the opening in its wall.
  Eigen::AlignedBox2d corridor;            // The first (southmost) wing's corridor.
  // Every wing's corridor, south to north (corridors[0] == corridor), and the
  // wing of each room (same order as rooms); the spines (none with one wing).
  std::vector<Eigen::AlignedBox2d> corridors;
  std::vector<int> room_wing;
  std::vector<Eigen::AlignedBox2d> spines;
};

// The whole hospital floor of issue 17 §4: five 120 m wings of 24 rooms (5-7 m
// deep) at 0.05 m with 0.15 m walls, joined by the two spines: 120 rooms and
// about 8,900 m² of floor in 126 x 86 m. The seed places the rooms and doors.
BuildingOptions HospitalFloorOptions(uint64_t seed);

// REQUIRES: rooms >= 1, wings >= 1 and the rooms fit (length >= rooms per side
// x min_room_width).
Building GenerateBuilding(const BuildingOptions& options);

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_BUILDING_GENERATOR_H_
