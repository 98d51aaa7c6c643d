#include "shared/mapping/frontier_detection.h"

#include <algorithm>
#include <cmath>

#include "shared/core/map_tiles.h"

namespace cartomatic::mapping {
namespace {

constexpr uint8_t kUnknown = static_cast<uint8_t>(CellState::kUnknown);
constexpr uint8_t kFree = static_cast<uint8_t>(CellState::kFree);
constexpr uint8_t kOccupied = static_cast<uint8_t>(CellState::kOccupied);

class FrontierTest {
 public:
  FrontierTest(const Grid2D<uint8_t>& state, int clearance)
      : state_(state), clearance_(clearance) {}

  bool operator()(int i, int j) const {
    if (state_.at(i, j) != kFree) return false;
    if (!Unknown(i + 1, j) && !Unknown(i - 1, j) && !Unknown(i, j + 1) && !Unknown(i, j - 1)) {
      return false;
    }
    if (clearance_ == 0) return true;
    for (int dj = -clearance_; dj <= clearance_; ++dj) {
      for (int di = -clearance_; di <= clearance_; ++di) {
        if (state_.ValueOr(CellIndex(i + di, j + dj), kUnknown) == kOccupied) return false;
      }
    }
    return true;
  }

 private:
  bool Unknown(int i, int j) const { return state_.ValueOr(CellIndex(i, j), kUnknown) == kUnknown; }

  const Grid2D<uint8_t>& state_;
  int clearance_;
};

}  // namespace

Grid2D<uint8_t> ClassifyCells(const Grid2D<uint8_t>& occupancy, int occupied_percent) {
  Grid2D<uint8_t> state(occupancy.limits(), kUnknown);
  for (size_t k = 0; k < occupancy.data().size(); ++k) {
    const uint8_t v = occupancy.data()[k];
    if (v == kUnknownCell) continue;
    state.data()[k] = v >= occupied_percent ? kOccupied : kFree;
  }
  return state;
}

std::vector<FrontierCluster> DetectFrontierClusters(const Grid2D<uint8_t>& cell_states,
                                                    const FrontierOptions& options) {
  const MapLimits& limits = cell_states.limits();
  const int w = cell_states.width(), h = cell_states.height();
  const FrontierTest is_frontier(cell_states, std::max(0, options.obstacle_clearance_cells));
  const size_t min_cells =
      static_cast<size_t>(std::max(1.0, std::ceil(options.min_size / limits.resolution() - 1e-9)));
  Grid2D<uint8_t> seen(limits, 0);
  std::vector<FrontierCluster> clusters;
  std::vector<CellIndex> stack;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (seen.at(i, j) || !is_frontier(i, j)) continue;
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
            if (!cell_states.Contains(n) || seen.at(n) || !is_frontier(n.x(), n.y())) continue;
            seen.at(n) = 1;
            stack.push_back(n);
          }
        }
      }
      if (cells.size() < min_cells) continue;
      std::sort(cells.begin(), cells.end(), [](const CellIndex& a, const CellIndex& b) {
        return a.y() != b.y() ? a.y() < b.y() : a.x() < b.x();
      });
      int64_t sum_i = 0, sum_j = 0;
      for (const CellIndex& c : cells) {
        sum_i += c.x();
        sum_j += c.y();
      }
      const double n = static_cast<double>(cells.size());
      const Eigen::Vector2d centroid =
          limits.origin() +
          limits.resolution() * Eigen::Vector2d(double(sum_i) / n + 0.5, double(sum_j) / n + 0.5);
      clusters.push_back(FrontierCluster{std::move(cells), centroid});
    }
  }
  return clusters;
}

}  // namespace cartomatic::mapping
