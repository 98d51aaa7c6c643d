#include "robot/exploration/cost_matrix.h"

#include <algorithm>

namespace cartomatic::exploration {

int Rank(const CostMatrix& c, int i, int j) {
  const float own = c.at(i, j);
  int rank = 0;
  for (int k = 0; k < c.robots(); ++k) rank += c.at(k, j) < own;
  return rank;
}

CostMatrix CostsFromFrontierWavefronts(const Grid2D<uint8_t>& passable,
                                       std::span<const CellIndex> robot_cells, int own,
                                       std::span<const Frontier> frontiers,
                                       const WavefrontOptions& options) {
  const int n = static_cast<int>(robot_cells.size());
  const int m = static_cast<int>(frontiers.size());
  CARTO_CHECK(own >= 0 && own < n);
  CostMatrix c(n, m);
  for (int j = 0; j < m; ++j) {
    // Paper §V: "the propagation of a wavefront is stopped when it encounters
    // its location".
    const Wavefront wf =
        Wavefront::Propagate(passable, frontiers[j].cells, options, robot_cells[own]);
    for (int k = 0; k < n; ++k) c.at(k, j) = wf.Distance(robot_cells[k]);
  }
  return c;
}

CostMatrix CostsFromRobotWavefronts(const Grid2D<uint8_t>& passable,
                                    std::span<const CellIndex> robot_cells,
                                    std::span<const Frontier> frontiers,
                                    const WavefrontOptions& options) {
  const int n = static_cast<int>(robot_cells.size());
  const int m = static_cast<int>(frontiers.size());
  CostMatrix c(n, m);
  for (int k = 0; k < n; ++k) {
    const Wavefront wf = Wavefront::Propagate(passable, robot_cells.subspan(k, 1), options);
    for (int j = 0; j < m; ++j) {
      float best = CostMatrix::kInfinity;
      for (const CellIndex& cell : frontiers[j].cells) best = std::min(best, wf.Distance(cell));
      c.at(k, j) = best;
    }
  }
  return c;
}

CostMatrix CostsFromWavefronts(std::span<const Wavefront> waves,
                               std::span<const Frontier> frontiers) {
  const int n = static_cast<int>(waves.size());
  const int m = static_cast<int>(frontiers.size());
  CostMatrix c(n, m);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < m; ++j) {
      float best = CostMatrix::kInfinity;
      for (const CellIndex& cell : frontiers[j].cells)
        best = std::min(best, waves[k].Distance(cell));
      c.at(k, j) = best;
    }
  }
  return c;
}

}  // namespace cartomatic::exploration
