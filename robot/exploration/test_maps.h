// Hand-carved occupancy grids for the exploration tests (wire encoding).
#ifndef CARTOMATIC_ROBOT_EXPLORATION_TEST_MAPS_H_
#define CARTOMATIC_ROBOT_EXPLORATION_TEST_MAPS_H_

#include <cstdint>

#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"

namespace cartomatic::exploration::testing {

inline constexpr double kTestResolution = 0.1;
inline constexpr uint8_t kFreeCell = 0;
inline constexpr uint8_t kWallCell = 100;

// A w x h grid at 0.1 m, all unknown.
inline Grid2D<uint8_t> UnknownMap(int w, int h) {
  return Grid2D<uint8_t>(MapLimits(kTestResolution, Eigen::Vector2d::Zero(), w, h), kUnknownCell);
}

// Sets cells [i0, i1) x [j0, j1) to `value`.
inline void Fill(Grid2D<uint8_t>* g, int i0, int j0, int i1, int j1, uint8_t value) {
  for (int j = j0; j < j1; ++j) {
    for (int i = i0; i < i1; ++i) g->at(i, j) = value;
  }
}

// A free room [i0, i1) x [j0, j1) with a one-cell wall around it.
inline void Room(Grid2D<uint8_t>* g, int i0, int j0, int i1, int j1) {
  Fill(g, i0 - 1, j0 - 1, i1 + 1, j1 + 1, kWallCell);
  Fill(g, i0, j0, i1, j1, kFreeCell);
}

}  // namespace cartomatic::exploration::testing

#endif  // CARTOMATIC_ROBOT_EXPLORATION_TEST_MAPS_H_
