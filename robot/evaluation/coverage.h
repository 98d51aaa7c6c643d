// Exploration coverage (issue 4; paper §V, Fig. 6 "time to fully explore"):
// which part of a floor plan robots can map at all, and how much of it a map
// knows.
//
// The reachable area is defined by the robot's footprint, not by what a LIDAR
// could glimpse: ReachableArea = every free cell within robot_radius of a
// position the robot's centre can reach from the start cells (the space its
// footprint can sweep). Each such cell lies in the wall-free disc around a
// reachable centre, so a robot standing there sees it: 100 % is attainable.
// Space only visible through gaps narrower than the robot (and walls) is not
// counted; a map that knows it is not penalised either.
#ifndef CARTOMATIC_ROBOT_EVALUATION_COVERAGE_H_
#define CARTOMATIC_ROBOT_EVALUATION_COVERAGE_H_

#include <cstdint>
#include <span>

#include "shared/core/grid2d.h"

namespace cartomatic::evaluation {

// floor_plan: occupancy in the wire encoding (0..100 percent, kUnknownCell);
// >= 65 % (map_server's occupied_thresh, the simulator's walls) and unknown are
// walls, and so is everything outside the grid. start_cells: cells of
// floor_plan; ones closer than robot_radius to a wall are ignored. The robot's
// centre may be where the Euclidean distance to every wall cell (centre to
// centre) exceeds robot_radius; reachability is 8-connected as in
// shared/core/wavefront.h. Returns a mask over floor_plan's limits: 1 =
// reachable area as defined above.
Grid2D<uint8_t> ReachableArea(const Grid2D<uint8_t>& floor_plan,
                              std::span<const CellIndex> start_cells, double robot_radius);

struct CoverageCount {
  int64_t reachable = 0;  // Non-zero cells of the reachable mask.
  int64_t known = 0;      // ...of which the map knows (not kUnknownCell).
  double fraction() const { return reachable > 0 ? double(known) / double(reachable) : 0.0; }
};

// How much of `reachable` (a mask, e.g. ReachableArea) `map` knows: a reachable
// cell counts as known when the map cell containing its centre is not
// kUnknownCell (outside the map = unknown). The two grids may differ in origin,
// resolution and extent: they are related through world coordinates only. map
// is any wire-encoded grid: one robot's, or a merged fleet map.
CoverageCount CountCoverage(const Grid2D<uint8_t>& reachable, const Grid2D<uint8_t>& map);

// CountCoverage(reachable, map).fraction(): 0 for an empty mask.
double Coverage(const Grid2D<uint8_t>& reachable, const Grid2D<uint8_t>& map);

// For incremental coverage over a map of fixed limits (the exploration
// simulator): per map cell, the number of reachable cells whose centre it
// contains. The sum of the weights of the known map cells is exactly
// CountCoverage(...).known; the total is CountCoverage(...).reachable minus the
// reachable cells outside map_limits.
Grid2D<int32_t> CoverageWeights(const Grid2D<uint8_t>& reachable, const MapLimits& map_limits);

}  // namespace cartomatic::evaluation

#endif  // CARTOMATIC_ROBOT_EVALUATION_COVERAGE_H_
