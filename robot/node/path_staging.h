// Far goals go in stages: A* to a waypoint some way along the 2D wavefront
// path, re-planned as the robot drives. One long 4D search can exhaust its
// expansion budget where the 2D heuristic leads into a place the lattice cannot
// pass (every robot of a hospital mission once ended stuck on its way home
// like this); a short one stays cheap, and the map changes on the way anyway.
#ifndef CARTOMATIC_ROBOT_NODE_PATH_STAGING_H_
#define CARTOMATIC_ROBOT_NODE_PATH_STAGING_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "shared/core/grid2d.h"

namespace cartomatic::node {

inline constexpr double kStageDistance = 10.0;  // m of 2D path per A* stage.

// The point `stage_distance` along the shortest 8-connected path from `start`
// to `goal` (world, m) over `passable` (non-zero: the robot's centre may be
// there), or nullopt when the goal is closer than 1.2 x that, in a straight
// line or along the path (plan straight to it), or no path is found (let A*
// report it). Start and goal snap to the nearest passable cell within 3 cells.
std::optional<Eigen::Vector2d> StageWaypoint(const Grid2D<uint8_t>& passable,
                                             const Eigen::Vector2d& start,
                                             const Eigen::Vector2d& goal,
                                             double stage_distance = kStageDistance);

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_PATH_STAGING_H_
