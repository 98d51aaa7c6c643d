// Small hand-built floor plans for the simulator's unit tests (test-only).
#ifndef CARTOMATIC_ROBOT_SIM_TEST_WORLDS_H_
#define CARTOMATIC_ROBOT_SIM_TEST_WORLDS_H_

#include <cmath>
#include <cstdint>

#include "shared/core/grid2d.h"

namespace cartomatic::sim::testing {

// A free rectangle of inner size width x height (m) at origin (0, 0) with a
// one-cell wall around it: the free space is [res, res + width] x [res, res + height].
inline Grid2D<uint8_t> BoxRoom(double width, double height, double resolution) {
  const int w = static_cast<int>(std::lround(width / resolution)) + 2;
  const int h = static_cast<int>(std::lround(height / resolution)) + 2;
  Grid2D<uint8_t> grid(MapLimits(resolution, Eigen::Vector2d::Zero(), w, h), 0);
  for (int i = 0; i < w; ++i) grid.at(i, 0) = grid.at(i, h - 1) = 100;
  for (int j = 0; j < h; ++j) grid.at(0, j) = grid.at(w - 1, j) = 100;
  return grid;
}

// Marks the cells of column i (a one-pixel wall along y) as walls.
inline void AddVerticalWall(Grid2D<uint8_t>& grid, int i) {
  for (int j = 0; j < grid.height(); ++j) grid.at(i, j) = 100;
}

// A one-pixel, 8-connected diagonal staircase: cells (i0 + k, j0 + k).
inline void AddDiagonalWall(Grid2D<uint8_t>& grid, int i0, int j0, int length) {
  for (int k = 0; k < length; ++k) {
    const CellIndex c(i0 + k, j0 + k);
    if (grid.Contains(c)) grid.at(c) = 100;
  }
}

}  // namespace cartomatic::sim::testing

#endif  // CARTOMATIC_ROBOT_SIM_TEST_WORLDS_H_
