// Issue 17 §4: where a robot coming home parks when parked peers wall its own
// start in. Twenty robots start in a block 0.6 m apart; the robots that come
// home first fill its outer places, and a parked robot is an obstacle (the
// planner's inflation closes the 0.35 m between two of them), so the inner
// places cannot be reached any more. Such a robot parks at the nearest free
// place it can reach instead, and says so.
#ifndef CARTOMATIC_ROBOT_NODE_PARKING_H_
#define CARTOMATIC_ROBOT_NODE_PARKING_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>

#include "shared/core/grid2d.h"

namespace cartomatic::node {

struct ParkingOptions {
  double spacing = 0.6;     // At least this far from every peer's centre (m): the start's spacing.
  double max_radius = 6.0;  // Look this far from the start (m).
};

// The cell centre nearest to `home` (ties: lowest cell index) within
// options.max_radius that is passable (non-zero in `passable`: the robot's
// centre may be there), reachable from `from` over passable cells
// (8-connected; `from` snaps to the nearest passable cell within 3 cells), and
// at least options.spacing from every point of `peers`. nullopt when there is
// none, or `from` is not near a passable cell.
std::optional<Eigen::Vector2d> NearestFreeParking(const Grid2D<uint8_t>& passable,
                                                  const Eigen::Vector2d& from,
                                                  const Eigen::Vector2d& home,
                                                  std::span<const Eigen::Vector2d> peers,
                                                  const ParkingOptions& options = {});

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_PARKING_H_
