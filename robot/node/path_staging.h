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

// Where a plan goes: a waypoint on the way or the goal itself, and how far the
// goal is along the 2D path when that was measured.
struct PathStage {
  std::optional<Eigen::Vector2d> waypoint;  // nullopt: plan straight to the goal.
  // The shortest 8-connected path from start to goal over `passable` (m);
  // nullopt when not measured (the goal is near in a straight line, or a
  // start or goal is not passable) or when there is no path.
  std::optional<double> path_distance;
  // The wavefront ran from a passable start and goal and did not reach the
  // goal: no 8-connected way, so no lattice path either (the node gives the
  // goal up without spending A*'s expansion budget on it).
  bool no_path = false;
};

// StageWaypoint's answer with the path length it measured on the way: the
// node's progress towards a far goal is along this path, not the straight
// line (a whole hospital floor: the way to a goal 60 m off can lead away from
// it for longer than progress_timeout).
PathStage StagePath(const Grid2D<uint8_t>& passable, const Eigen::Vector2d& start,
                    const Eigen::Vector2d& goal, double stage_distance = kStageDistance);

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
