// RobotNode's rule for keeping its path between plans (issue 17, helper cpu8;
// option mission.keep_clear_path, off by default: docs/node.md). The rest of
// RobotNode is in robot_node.cpp.
#include "robot/node/path_check.h"
#include "robot/node/robot_node.h"

namespace cartomatic::node {

bool RobotNode::KeepPath(Time now, std::optional<Grid2D<uint8_t>>* view) {
  // A plan takes the merged view, an exact distance map and a lattice over the
  // whole map (~1/3 of a node's CPU late in a mission, docs/benchmarks.md):
  // keep the trajectory while it is provably still one the planner accepts.
  if (!options_.mission.keep_clear_path) return false;
  // A way home is re-planned as before: a kept one is not re-optimised as the
  // map grows, and the return has a deadline (mission_reproducible's robots
  // came home late with it kept).
  if (mission_.mode() == RobotMode::kReturning) return false;
  if (!mission_.goal() || mission_.goal()->point != planned_goal_) return false;
  switch (follower_state_) {
    case control::FollowerState::kFollowing:
    case control::FollowerState::kTurningInPlace:
      break;
    default:  // No trajectory, at its end, or stopped by the map or the sonar: plan again.
      return false;
  }
  last_plan_ = now;  // The next check in replan_period.
  PathCheckOptions check;
  check.inflation_radius = options_.planner.inflation_radius;
  check.occupied_percent = options_.map.occupied_percent;
  *view = FleetView(now);
  if (CheckPath(**view, path_, follower_.progress(), slam_.pose().translation(), check).verdict !=
      PathVerdict::kClear) {
    return false;
  }
  ++paths_kept_;
  return true;
}

}  // namespace cartomatic::node
