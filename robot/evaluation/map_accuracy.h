// Accuracy of a built map against the floor plan it was built in (issue 3's
// simulated-drive check, later the mission summary): how many mapped obstacle
// cells lie on a true wall (precision) and how many of the walls the robot
// could have seen were mapped (recall), each within a tolerance in cells.
#ifndef CARTOMATIC_ROBOT_EVALUATION_MAP_ACCURACY_H_
#define CARTOMATIC_ROBOT_EVALUATION_MAP_ACCURACY_H_

#include <cstdint>

#include "shared/core/grid2d.h"

namespace cartomatic::evaluation {

struct MapAccuracyOptions {
  int tolerance_cells = 1;  // A match may be this many cells (of the finer grid) away.
  // Which walls count for recall. false: every wall cell within tolerance + 1
  // cells of mapped free space, which also counts the inside of thick walls and
  // the far face of thin ones when only the near face was seen. true: only wall
  // cells with a floor-plan free 4-neighbour that lies within tolerance of
  // mapped free space (a face the robot stood in front of).
  bool faces_only = false;
};

struct MapAccuracy {
  int64_t mapped_obstacles = 0;  // Obstacle cells in the map.
  int64_t near_wall = 0;         // ...of which within tolerance of a wall cell.
  int64_t observed_walls = 0;    // Wall cells next to space the map knows to be free.
  int64_t recalled_walls = 0;    // ...of which within tolerance of a mapped obstacle.
  double precision() const { return mapped_obstacles ? double(near_wall) / mapped_obstacles : 0; }
  double recall() const { return observed_walls ? double(recalled_walls) / observed_walls : 0; }
};

// map_obstacles: non-zero = obstacle in the built map; map_free: non-zero =
// known free in the built map (same limits as map_obstacles); walls: non-zero
// = wall in the floor plan. The grids may differ in resolution and extent;
// positions are compared in world coordinates (cell centres). A wall cell
// counts for recall only where the map has free space near it (the walls the
// robot saw, not the whole building; see MapAccuracyOptions::faces_only).
// True when `grid` has a non-zero cell within `radius` metres (square window)
// of world point p.
bool AnyNear(const Grid2D<uint8_t>& grid, const Eigen::Vector2d& p, double radius);

MapAccuracy CompareWithFloorPlan(const Grid2D<uint8_t>& map_obstacles,
                                 const Grid2D<uint8_t>& map_free, const Grid2D<uint8_t>& walls,
                                 const MapAccuracyOptions& options = {});

}  // namespace cartomatic::evaluation

#endif  // CARTOMATIC_ROBOT_EVALUATION_MAP_ACCURACY_H_
