// Frontier detection (Yamauchi 1997, the paper's ref. [17]; paper §V: "the
// targets assigned to robots are borders between known and unknown cells"):
// the one detector of the robots' exploration (robot/exploration, which adds
// footprint reachability and a goal cell) and the station's map (global_map.h).
#ifndef CARTOMATIC_SHARED_MAPPING_FRONTIER_DETECTION_H_
#define CARTOMATIC_SHARED_MAPPING_FRONTIER_DETECTION_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/occupancy_grid.h"

namespace cartomatic::mapping {

// The CellState (as uint8_t) of every cell of a wire-encoded map (0..100
// percent, kUnknownCell): unknown at kUnknownCell, occupied at
// occupied_percent or more, free below.
Grid2D<uint8_t> ClassifyCells(const Grid2D<uint8_t>& occupancy, int occupied_percent);

struct FrontierOptions {
  double min_size = 0.3;  // Clusters of fewer than min_size / resolution cells are noise (m).
  // Free cells with an occupied cell within this many cells (in x and in y)
  // are not frontier cells: grazing beams leave free cells inside wall bands,
  // next to the unknown behind the wall. 0 = off.
  int obstacle_clearance_cells = 0;
};

struct FrontierCluster {
  std::vector<CellIndex> cells;  // In scan order (j, then i).
  Eigen::Vector2d centroid;      // Mean of the cells' centres (world, m).
};

// Frontier cells are free cells 4-adjacent to an unknown cell (outside the
// grid counts as unknown, as in OccupancyGrid::IsUnknown) and clear of
// obstacles by obstacle_clearance_cells, clustered by 8-connectivity; clusters
// of fewer than min_size / resolution cells (at least 1) are dropped.
// Deterministic: clusters in scan order of their first cell.
// REQUIRES: `cell_states` holds CellState values (ClassifyCells).
std::vector<FrontierCluster> DetectFrontierClusters(const Grid2D<uint8_t>& cell_states,
                                                    const FrontierOptions& options = {});

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_FRONTIER_DETECTION_H_
