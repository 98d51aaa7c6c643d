#include "robot/node/parking.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "robot/exploration/frontiers.h"

namespace cartomatic::node {

std::optional<Eigen::Vector2d> NearestFreeParking(const Grid2D<uint8_t>& passable,
                                                  const Eigen::Vector2d& from,
                                                  const Eigen::Vector2d& home,
                                                  std::span<const Eigen::Vector2d> peers,
                                                  const ParkingOptions& options) {
  const MapLimits& limits = passable.limits();
  if (limits.num_cells() == 0) return std::nullopt;
  const std::optional<CellIndex> start =
      exploration::NearestPassable(passable, limits.WorldToCell(from), 3);
  if (!start) return std::nullopt;
  // Every cell the robot can reach (a flood over the passable cells).
  Grid2D<uint8_t> reached(limits, 0);
  std::vector<CellIndex> stack = {*start};
  reached.at(*start) = 1;
  while (!stack.empty()) {
    const CellIndex c = stack.back();
    stack.pop_back();
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const CellIndex n(c.x() + di, c.y() + dj);
        if (!limits.Contains(n) || reached.at(n) != 0 || passable.at(n) == 0) continue;
        reached.at(n) = 1;
        stack.push_back(n);
      }
    }
  }
  // The nearest reached cell to the start that keeps the spacing.
  const int r = static_cast<int>(std::ceil(options.max_radius / limits.resolution()));
  const CellIndex centre = limits.WorldToCell(home);
  std::optional<Eigen::Vector2d> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int j = centre.y() - r; j <= centre.y() + r; ++j) {
    for (int i = centre.x() - r; i <= centre.x() + r; ++i) {
      const CellIndex c(i, j);
      if (!limits.Contains(c) || reached.at(c) == 0) continue;
      const Eigen::Vector2d p = limits.CellCenter(c);
      const double d = (p - home).norm();
      if (d > options.max_radius || d >= best_distance) continue;
      const bool spaced = std::all_of(peers.begin(), peers.end(), [&](const Eigen::Vector2d& q) {
        return (q - p).norm() >= options.spacing;
      });
      if (!spaced) continue;
      best = p;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace cartomatic::node
