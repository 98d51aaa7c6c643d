// RobotNode and its peers on the way (issue 17 §4): the fleet view the node
// plans on, and what it does when a plan fails with peers in the way — waits
// for peers standing in it, parks beside a start walled in by parked peers.
// The rest of RobotNode is in robot_node.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "robot/node/parking.h"
#include "robot/node/robot_node.h"

namespace cartomatic::node {
namespace {

// Robots see each other: a peer's body is an obstacle in the maps of the robots
// that saw it, and the cells under a robot's own body are unknown to its own
// LIDAR. Where a robot stands now is neither a wall nor unexplored.
constexpr double kFootprintRadius = 0.25;  // Circumscribes MiniRex's 0.25 m square, with margin.

// A parked robot as an obstacle: its body (half-side 0.125 m) plus margin, but
// no more: robots park 0.6 m apart in the start area, and the planner inflates
// obstacles by another 0.20 m, so a larger disc would cover a neighbour's home.
constexpr double kParkedRadius = 0.15;

// A failed plan is the peers' doing when one that is an obstacle in the view
// stands this close to the robot or to its goal (m): 0.6 m spacing, a ring of
// neighbours and the next ring's reach.
constexpr double kBlockingRange = 1.5;
// The start is walled in when a parked peer stands this close to it (m): the
// start block's neighbours, 0.6 m and 0.85 m away.
constexpr double kWalledIn = 1.0;

// A robot that makes no progress into a walled-in start parks where it stands
// when it is this close to the start (m)...
constexpr double kParkHere = 3.0;
// ...and at least this far from every peer that is an obstacle (m): the
// start block's spacing, less a margin for the estimates.
constexpr double kParkSpacing = 0.5;

// Yield rule (issue 17 §4): two driving robots closer than this (m), each
// heading at the other (within kYieldCone of the line between them): the one
// with the higher id stops, so that the other sees it standing and plans
// around it instead of both driving on into each other.
constexpr double kYieldDistance = 2.0;
constexpr double kYieldCone = 0.5;  // cos 60°.

// Sets the cells within `radius` of each centre to `value`.
void StampFootprints(const std::vector<Eigen::Vector2d>& centres, double radius, uint8_t value,
                     Grid2D<uint8_t>* map) {
  const MapLimits& limits = map->limits();
  const int r = static_cast<int>(std::ceil(radius / limits.resolution()));
  for (const Eigen::Vector2d& p : centres) {
    const CellIndex c = limits.WorldToCell(p);
    for (int dj = -r; dj <= r; ++dj) {
      for (int di = -r; di <= r; ++di) {
        const CellIndex cell(c.x() + di, c.y() + dj);
        if (!limits.Contains(cell)) continue;
        if ((limits.CellCenter(cell) - p).norm() > radius) continue;
        map->at(cell) = value;
      }
    }
  }
}

// "robots 3, 7" / "robot 3".
std::string RobotList(const std::vector<int>& robots) {
  std::string text = robots.size() == 1 ? "robot " : "robots ";
  for (size_t k = 0; k < robots.size(); ++k) {
    if (k > 0) text += ", ";
    text += std::to_string(robots[k]);
  }
  return text;
}

}  // namespace

Grid2D<uint8_t> RobotNode::FleetView(Time now, bool standing_peers_block) {
  broadcaster_.Refresh();
  Grid2D<uint8_t> merged = fleet_.Merge();
  // Where a robot drives now is free; where one is parked (idle, done,
  // aborted, stuck) is an obstacle for as long as it stays there, and so is a
  // driving one that has stood still for peers.standing_time (issue 17 §4: a
  // fleet leaving its start block, two robots meeting head-on in a corridor —
  // planned through each other, the safety stops held both for good). The
  // SLAM maps do not hold robot bodies (OnScan drops the returns off peers).
  std::vector<Eigen::Vector2d> moving = {slam_.pose().translation()};
  std::vector<Eigen::Vector2d> obstacles;
  view_obstacles_.clear();
  for (const PeerState& peer : peers_.Active(now)) {
    const bool drives = peer.mode == RobotMode::kExploring || peer.mode == RobotMode::kReturning;
    const bool standing =
        drives && standing_peers_block &&
        ToSeconds(now) - ToSeconds(peer.still_since) >= options_.peers.standing_time;
    if (drives && !standing) {
      moving.push_back(peer.pose.translation());
      continue;
    }
    obstacles.push_back(peer.pose.translation());
    view_obstacles_.push_back({peer.robot, peer.pose.translation(), drives});
  }
  StampFootprints(moving, kFootprintRadius, 0, &merged);
  StampFootprints(obstacles, kParkedRadius, 100, &merged);
  return merged;
}

std::optional<int> RobotNode::YieldTo(Time now) const {
  const Pose2& own = slam_.pose();
  for (const PeerState& peer : peers_.Active(now)) {
    if (peer.robot > robot_) continue;  // The lower id has the way.
    if (peer.mode != RobotMode::kExploring && peer.mode != RobotMode::kReturning) continue;
    const Eigen::Vector2d to_peer = peer.pose.translation() - own.translation();
    const double d = to_peer.norm();
    if (d > kYieldDistance || d < 1e-6) continue;
    const Eigen::Vector2d u = to_peer / d;
    const Eigen::Vector2d own_heading(own.cos_theta(), own.sin_theta());
    const Eigen::Vector2d peer_heading(peer.pose.cos_theta(), peer.pose.sin_theta());
    if (own_heading.dot(u) > kYieldCone && peer_heading.dot(-u) > kYieldCone) return peer.robot;
  }
  return std::nullopt;
}

bool RobotNode::ParkBesideWalledInStart(Time now) {
  const std::optional<MissionGoal>& goal = mission_.goal();
  if (!goal || !goal->home || goal->parking_spot) return false;
  const Eigen::Vector2d position = slam_.pose().translation();
  if ((position - goal->point).norm() > kParkHere) return false;
  std::vector<int> walling;
  for (const ViewObstacle& o : view_obstacles_) {
    if ((o.position - position).norm() < kParkSpacing) return false;
    if (!o.drives && (o.position - goal->point).norm() <= kWalledIn) walling.push_back(o.robot);
  }
  if (walling.empty()) return false;
  mission_.ParkInstead(now, position, "no way into the start between parked " + RobotList(walling));
  path_.clear();
  follower_.SetTrajectory({});
  return true;
}

bool RobotNode::OnPlanFailed(Time now, const Grid2D<uint8_t>& view, const Grid2D<uint8_t>& passable,
                             const Eigen::Vector2d& start, const std::string& why) {
  const MissionGoal goal = *mission_.goal();
  // Issue 17 §4: a way home into a start that parked peers wall in. Waiting
  // does not help (they stay): park at the nearest free place instead.
  if (goal.home && !goal.parking_spot) {
    std::vector<int> walling;
    std::vector<Eigen::Vector2d> peers;
    for (const ViewObstacle& o : view_obstacles_) {
      peers.push_back(o.position);
      if (!o.drives && (o.position - goal.point).norm() <= kWalledIn) walling.push_back(o.robot);
    }
    if (!walling.empty()) {
      if (const std::optional<Eigen::Vector2d> spot =
              NearestFreeParking(passable, start, goal.point, peers, {})) {
        mission_.ParkInstead(now, *spot, "the start is walled in by parked " + RobotList(walling));
        path_.clear();
        return PlanToGoal(now, &view);
      }
    }
  }
  // Peers standing in the way (the start block, a head-on meeting): stand
  // still and plan again, up to mission.max_hold per goal.
  std::vector<int> blocking;
  for (const ViewObstacle& o : view_obstacles_) {
    if ((o.position - slam_.pose().translation()).norm() <= kBlockingRange ||
        (o.position - goal.point).norm() <= kBlockingRange) {
      blocking.push_back(o.robot);
    }
  }
  if (!blocking.empty() &&
      mission_.Hold(now, options_.mission.replan_period,
                    why + "; waiting for " + RobotList(blocking) + " standing in the way")) {
    path_.clear();
    follower_.SetTrajectory({});
    return false;
  }
  GiveUpGoal(now, why);
  return false;
}

}  // namespace cartomatic::node
