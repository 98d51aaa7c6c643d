#include "robot/exploration/frontiers.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shared/core/distance_map.h"
#include "shared/core/map_tiles.h"
#include "shared/core/wavefront.h"

namespace cartomatic::exploration {
namespace {

constexpr uint8_t kUnknown = static_cast<uint8_t>(CellState::kUnknown);
constexpr uint8_t kFree = static_cast<uint8_t>(CellState::kFree);
constexpr uint8_t kOccupied = static_cast<uint8_t>(CellState::kOccupied);

bool IsUnknown(const Grid2D<uint8_t>& state, int i, int j) {
  return state.ValueOr(CellIndex(i, j), kUnknown) == kUnknown;
}

bool IsFrontierCell(const Grid2D<uint8_t>& state, int i, int j) {
  return state.at(i, j) == kFree && (IsUnknown(state, i + 1, j) || IsUnknown(state, i - 1, j) ||
                                     IsUnknown(state, i, j + 1) || IsUnknown(state, i, j - 1));
}

}  // namespace

ExplorationMap BuildExplorationMap(const Grid2D<uint8_t>& occupancy,
                                   const ExplorationMapOptions& options) {
  const MapLimits& limits = occupancy.limits();
  ExplorationMap map{Grid2D<uint8_t>(limits, kUnknown), Grid2D<uint8_t>(limits, 0)};
  Grid2D<uint8_t> obstacles(limits, 0);
  for (size_t k = 0; k < occupancy.data().size(); ++k) {
    const uint8_t v = occupancy.data()[k];
    if (v == kUnknownCell) continue;
    const bool occupied = v >= options.occupied_percent;
    map.state.data()[k] = occupied ? kOccupied : kFree;
    obstacles.data()[k] = occupied;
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
  const Grid2D<uint8_t>& state = map.state;
  const MapLimits& limits = state.limits();
  const int w = state.width(), h = state.height();
  // Reachability over the same graph as the cost wavefronts, so a kept
  // frontier always gets a finite cost from some robot.
  std::optional<Wavefront> reach;
  if (!robot_cells.empty()) reach = Wavefront::Propagate(map.passable, robot_cells);
  auto reachable = [&](const CellIndex& c) {
    return map.passable.at(c) && (!reach || reach->Distance(c) != Wavefront::kUnreached);
  };

  const size_t min_cells =
      static_cast<size_t>(std::max(1.0, std::ceil(options.min_size / limits.resolution() - 1e-9)));
  Grid2D<uint8_t> seen(limits, 0);
  std::vector<Frontier> frontiers;
  std::vector<CellIndex> stack;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (seen.at(i, j) || !IsFrontierCell(state, i, j)) continue;
      // Flood fill one 8-connected cluster.
      std::vector<CellIndex> cells;
      seen.at(i, j) = 1;
      stack.assign(1, CellIndex(i, j));
      while (!stack.empty()) {
        const CellIndex c = stack.back();
        stack.pop_back();
        cells.push_back(c);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const CellIndex n(c.x() + dx, c.y() + dy);
            if (!state.Contains(n) || seen.at(n) || !IsFrontierCell(state, n.x(), n.y())) continue;
            seen.at(n) = 1;
            stack.push_back(n);
          }
        }
      }
      if (cells.size() < min_cells) continue;
      std::sort(cells.begin(), cells.end(), [](const CellIndex& a, const CellIndex& b) {
        return a.y() != b.y() ? a.y() < b.y() : a.x() < b.x();
      });
      // Distances to the centroid in integers (scaled by the cell count), so
      // ties are exact and go to the first cell in scan order.
      const int64_t n = static_cast<int64_t>(cells.size());
      int64_t sum_i = 0, sum_j = 0;
      for (const CellIndex& c : cells) {
        sum_i += c.x();
        sum_j += c.y();
      }
      const Eigen::Vector2d centroid =
          limits.origin() + limits.resolution() * Eigen::Vector2d(double(sum_i) / double(n) + 0.5,
                                                                  double(sum_j) / double(n) + 0.5);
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
      frontiers.push_back(Frontier{std::move(cells), centroid, *target});
    }
  }
  return frontiers;
}

}  // namespace cartomatic::exploration
