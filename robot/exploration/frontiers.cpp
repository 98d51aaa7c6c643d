#include "robot/exploration/frontiers.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shared/core/distance_map.h"
#include "shared/core/wavefront.h"

namespace cartomatic::exploration {
namespace {

constexpr uint8_t kFree = static_cast<uint8_t>(CellState::kFree);
constexpr uint8_t kOccupied = static_cast<uint8_t>(CellState::kOccupied);

}  // namespace

ExplorationMap BuildExplorationMap(const Grid2D<uint8_t>& occupancy,
                                   const ExplorationMapOptions& options) {
  const MapLimits& limits = occupancy.limits();
  ExplorationMap map{mapping::ClassifyCells(occupancy, options.occupied_percent),
                     Grid2D<uint8_t>(limits, 0)};
  Grid2D<uint8_t> obstacles(limits, 0);
  for (size_t k = 0; k < map.state.data().size(); ++k) {
    obstacles.data()[k] = map.state.data()[k] == kOccupied;
  }
  const Grid2D<float> d2 = SquaredDistanceTransform(obstacles);
  const double r_cells = options.robot_radius / limits.resolution();
  const float r2 = static_cast<float>(r_cells * r_cells);
  for (size_t k = 0; k < d2.data().size(); ++k) {
    map.passable.data()[k] = map.state.data()[k] == kFree && d2.data()[k] > r2;
  }
  return map;
}

std::optional<CellIndex> NearestPassable(const Grid2D<uint8_t>& passable, const CellIndex& cell,
                                         int radius_cells) {
  std::optional<CellIndex> best;
  int best_d2 = radius_cells * radius_cells + 1;
  for (int dy = -radius_cells; dy <= radius_cells; ++dy) {
    for (int dx = -radius_cells; dx <= radius_cells; ++dx) {
      const int d2 = dx * dx + dy * dy;
      const CellIndex c(cell.x() + dx, cell.y() + dy);
      if (d2 < best_d2 && passable.ValueOr(c, 0)) {
        best_d2 = d2;
        best = c;
      }
    }
  }
  return best;
}

std::vector<Frontier> DetectFrontiers(const ExplorationMap& map,
                                      std::span<const CellIndex> robot_cells,
                                      const FrontierOptions& options) {
  // Reachability over the same graph as the cost wavefronts, so a kept
  // frontier always gets a finite cost from some robot.
  std::optional<Wavefront> reach;
  if (!robot_cells.empty()) reach = Wavefront::Propagate(map.passable, robot_cells);
  auto reachable = [&](const CellIndex& c) {
    return map.passable.at(c) && (!reach || reach->Distance(c) != Wavefront::kUnreached);
  };
  std::vector<Frontier> frontiers;
  for (mapping::FrontierCluster& cluster : mapping::DetectFrontierClusters(map.state, options)) {
    // Distances to the centroid in integers (scaled by the cell count), so
    // ties are exact and go to the first cell in scan order.
    const std::vector<CellIndex>& cells = cluster.cells;
    const int64_t n = static_cast<int64_t>(cells.size());
    int64_t sum_i = 0, sum_j = 0;
    for (const CellIndex& c : cells) {
      sum_i += c.x();
      sum_j += c.y();
    }
    std::optional<CellIndex> target;
    int64_t best = std::numeric_limits<int64_t>::max();
    for (const CellIndex& c : cells) {
      const int64_t di = n * c.x() - sum_i, dj = n * c.y() - sum_j;
      const int64_t d = di * di + dj * dj;
      if (d < best && reachable(c)) {
        best = d;
        target = c;
      }
    }
    if (!target) continue;  // No robot can get its footprint there.
    frontiers.push_back(Frontier{std::move(cluster.cells), cluster.centroid, *target});
  }
  return frontiers;
}

}  // namespace cartomatic::exploration
