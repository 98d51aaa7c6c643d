// The cost matrix C of MinPos (paper §V): C_kj = path distance from robot k
// to frontier F_j over the passable grid, by wavefront propagation (the
// paper's ref. [2], shared/core/wavefront.h).
//
// Two ways to fill it, giving the same ranks:
//  - CostsFromFrontierWavefronts, the paper's: one wavefront per frontier, all
//    its cells as sources, stopped when it reaches the deciding robot. m
//    wavefronts, each only as large as that robot's distance.
//  - CostsFromRobotWavefronts: the path graph is symmetric (wavefront.cpp), so
//    one wavefront per robot gives every C_kj: n wavefronts instead of m, and
//    one matrix serves all robots' decisions. Much cheaper when m >> n.
#ifndef CARTOMATIC_ROBOT_EXPLORATION_COST_MATRIX_H_
#define CARTOMATIC_ROBOT_EXPLORATION_COST_MATRIX_H_

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "robot/exploration/frontiers.h"
#include "shared/core/grid2d.h"
#include "shared/core/wavefront.h"

namespace cartomatic::exploration {

// Robots x frontiers, metres; kInfinity = unreachable or not computed.
class CostMatrix {
 public:
  static constexpr float kInfinity = std::numeric_limits<float>::infinity();

  CostMatrix(int robots, int frontiers)
      : robots_(robots),
        frontiers_(frontiers),
        costs_(static_cast<size_t>(robots) * frontiers, kInfinity) {}

  int robots() const { return robots_; }
  int frontiers() const { return frontiers_; }
  // REQUIRES: 0 <= k < robots(), 0 <= j < frontiers().
  float at(int k, int j) const { return costs_[static_cast<size_t>(k) * frontiers_ + j]; }
  float& at(int k, int j) { return costs_[static_cast<size_t>(k) * frontiers_ + j]; }

 private:
  int robots_;
  int frontiers_;
  std::vector<float> costs_;
};

// RK_ij of paper Algorithm 1: the number of robots k with C_kj < C_ij.
// REQUIRES: 0 <= i < c.robots(), 0 <= j < c.frontiers().
int Rank(const CostMatrix& c, int i, int j);

// The paper's method for the deciding robot `own`. What the matrix holds:
//  - row `own`: the exact C_own,j (kInfinity if F_j is unreachable from it);
//  - row k != own: the exact C_kj whenever C_kj < C_own,j (the wave settles
//    every cell closer than the one it stops at); otherwise either the exact
//    value or kInfinity, both >= C_own,j.
// So {k : C_kj < C_own,j} is the same set as with the full matrix, and Rank(c,
// own, j) is the true rank: all MinPos needs. Rows k != own must not be used
// for anything else (nearest distances of other robots, greedy).
// robot_cells: every robot's cell in `passable` (NearestPassable); a robot on
// a blocked cell reaches nothing. `passable` is borrowed for the call.
// With a finite options.max_distance, frontiers farther than that read kInfinity.
// REQUIRES: 0 <= own < robot_cells.size().
CostMatrix CostsFromFrontierWavefronts(const Grid2D<uint8_t>& passable,
                                       std::span<const CellIndex> robot_cells, int own,
                                       std::span<const Frontier> frontiers,
                                       const WavefrontOptions& options = {});

// The full matrix, exact everywhere: C_kj = min over F_j's passable cells of
// robot k's wavefront distance. Bit-identical to the exact entries above.
CostMatrix CostsFromRobotWavefronts(const Grid2D<uint8_t>& passable,
                                    std::span<const CellIndex> robot_cells,
                                    std::span<const Frontier> frontiers,
                                    const WavefrontOptions& options = {});

// The same matrix from robot wavefronts already computed (waves[k] from
// robot_cells[k] alone), so a caller can keep them, e.g. to extract paths.
CostMatrix CostsFromWavefronts(std::span<const Wavefront> waves,
                               std::span<const Frontier> frontiers);

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_COST_MATRIX_H_
