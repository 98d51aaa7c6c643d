// Whether the trajectory a robot follows still holds on a newer fleet map, so
// that the node re-plans (paper §VI: the 4D A* over the whole map) only when
// it must: when the path is blocked by what the robots have seen since (or by
// a parked robot), or when the robot has left it. docs/planning.md "When the
// node re-plans".
#ifndef CARTOMATIC_ROBOT_NODE_PATH_CHECK_H_
#define CARTOMATIC_ROBOT_NODE_PATH_CHECK_H_

#include <Eigen/Core>
#include <cstddef>
#include <string_view>

#include "robot/planning/trajectory.h"
#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"

namespace cartomatic::node {

struct PathCheckOptions {
  // The planner's: a sample is clear when the cell holding it is at least
  // this far (m, between cell centres) from every obstacle cell.
  double inflation_radius = 0.20;
  // Obstacle cells: known and at or above this occupancy percent (the node's
  // KnownObstacles; unknown space is not an obstacle).
  int occupied_percent = 65;
  // The robot is off the path when farther than this from the sample the
  // follower tracks (m).
  double off_path_tolerance = 0.30;
};

enum class PathVerdict {
  kClear,    // Every sample from `from` on is clear: keep the trajectory.
  kBlocked,  // A sample ahead is within the inflation of an obstacle (or off the map).
  kOffPath,  // The robot is too far from the tracked sample.
  kNoPath,   // Nothing left to check (empty, or `from` past the end).
};
std::string_view PathVerdictName(PathVerdict verdict);

struct PathCheck {
  PathVerdict verdict = PathVerdict::kNoPath;
  size_t blocked_at = 0;  // The first blocked sample (kBlocked only).
};

// Checks `trajectory` from sample `from` (the follower's progress) to its end
// against `view` (occupancy 0..100, kUnknownCell unknown; the node's fleet
// view), with the robot at `robot`. The segments between samples are checked
// at half a cell's spacing. Exactly the planner's clearance test
// (LatticePlanner::IsClear on DistanceMap::ComputeExact of the same
// obstacles): a clear verdict means the planner would accept every checked
// point on this map. O(samples × (inflation / resolution)²).
PathCheck CheckPath(const Grid2D<uint8_t>& view, const planning::Trajectory& trajectory,
                    size_t from, const Eigen::Vector2d& robot, const PathCheckOptions& options);

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_PATH_CHECK_H_
