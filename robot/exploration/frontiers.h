// Frontier detection (Yamauchi 1997, the paper's ref. [17]; paper §V: "the
// targets assigned to robots are borders between known and unknown cells").
//
// The exploration works on the wire encoding of the map (what robots share,
// paper §V: "each robot broadcasts periodically its location and a sub-sampled
// map"), classified once into cell states and a passable mask for the robot's
// footprint. The frontier cells and clusters are the shared detector's
// (shared/mapping/frontier_detection.h); reachability and the goal cell are
// exploration's.
#ifndef CARTOMATIC_ROBOT_EXPLORATION_FRONTIERS_H_
#define CARTOMATIC_ROBOT_EXPLORATION_FRONTIERS_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/occupancy_grid.h"
#include "shared/mapping/frontier_detection.h"

namespace cartomatic::exploration {

struct ExplorationMapOptions {
  int occupied_percent = 65;   // Wire occupancy >= this is an obstacle (map_server's default).
  double robot_radius = 0.18;  // Inflation (m): circumscribes MiniRex's 0.25 m square body.
};

// The map as exploration sees it.
//
// Passable = known free and farther than robot_radius from every obstacle
// cell (exact Euclidean distance transform). Unknown cells are not passable
// (the wave does not enter unexplored space) but do not inflate either: a
// frontier cell in the open stays passable, so robots can be sent to the
// border of the unknown. A wall hidden in the unknown is seen before the robot
// gets there.
struct ExplorationMap {
  Grid2D<uint8_t> state;     // CellState of every cell.
  Grid2D<uint8_t> passable;  // 1 where the robot's centre may be.
};

// REQUIRES: occupancy in the wire encoding (0..100 percent, kUnknownCell).
ExplorationMap BuildExplorationMap(const Grid2D<uint8_t>& occupancy,
                                   const ExplorationMapOptions& options = {});

// The passable cell nearest to `cell` (Euclidean; ties to the lowest j, then
// i) within radius_cells, or nullopt. Robots parked closer to a wall than the
// inflation radius use it to find their cell in the passable mask.
std::optional<CellIndex> NearestPassable(const Grid2D<uint8_t>& passable, const CellIndex& cell,
                                         int radius_cells);

// Exploration keeps no obstacle clearance: a frontier's goal must be passable
// (farther than robot_radius from every obstacle), which already leaves the
// free cells of wall bands out.
using FrontierOptions = mapping::FrontierOptions;

struct Frontier {
  std::vector<CellIndex> cells;  // Frontier cells in scan order (j, then i).
  Eigen::Vector2d centroid;      // Mean of the cells' centres (world, m).
  CellIndex target;              // Reachable frontier cell nearest the centroid: the goal.
};

// The clusters of mapping::DetectFrontierClusters on map.state, each kept if
// it has at least one passable cell connected to one of robot_cells over the
// passable mask (the same graph as Wavefront); with no robot cells, any
// passable cell will do. Deterministic: frontiers in scan order of their first
// cell.
std::vector<Frontier> DetectFrontiers(const ExplorationMap& map,
                                      std::span<const CellIndex> robot_cells,
                                      const FrontierOptions& options = {});

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_FRONTIERS_H_
