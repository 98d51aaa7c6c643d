#include "robot/evaluation/map_accuracy.h"

#include <algorithm>

namespace cartomatic::evaluation {

bool AnyNear(const Grid2D<uint8_t>& grid, const Eigen::Vector2d& p, double radius) {
  const MapLimits& l = grid.limits();
  const CellIndex lo = l.WorldToCell(p.array() - radius);
  const CellIndex hi = l.WorldToCell(p.array() + radius);
  for (int j = std::max(0, lo.y()); j <= std::min(l.height() - 1, hi.y()); ++j)
    for (int i = std::max(0, lo.x()); i <= std::min(l.width() - 1, hi.x()); ++i)
      if (grid.at(i, j)) return true;
  return false;
}

MapAccuracy CompareWithFloorPlan(const Grid2D<uint8_t>& map_obstacles,
                                 const Grid2D<uint8_t>& map_free, const Grid2D<uint8_t>& walls,
                                 const MapAccuracyOptions& options) {
  CARTO_CHECK(map_obstacles.limits() == map_free.limits());
  const double cell = std::max(map_obstacles.limits().resolution(), walls.limits().resolution());
  // Centres within the tolerance plus half a cell of the finer grid: with one
  // cell of tolerance on equal grids, the 8 neighbours match and nothing further.
  const double tol =
      options.tolerance_cells * cell +
      0.5 * std::min(map_obstacles.limits().resolution(), walls.limits().resolution());
  MapAccuracy a;
  const MapLimits& m = map_obstacles.limits();
  for (int j = 0; j < m.height(); ++j)
    for (int i = 0; i < m.width(); ++i) {
      if (!map_obstacles.at(i, j)) continue;
      ++a.mapped_obstacles;
      a.near_wall += AnyNear(walls, m.CellCenter(CellIndex(i, j)), tol);
    }
  const MapLimits& w = walls.limits();
  for (int j = 0; j < w.height(); ++j)
    for (int i = 0; i < w.width(); ++i) {
      if (!walls.at(i, j)) continue;
      const Eigen::Vector2d c = w.CellCenter(CellIndex(i, j));
      if (options.faces_only) {
        bool seen_face = false;
        for (const CellIndex& d :
             {CellIndex(1, 0), CellIndex(-1, 0), CellIndex(0, 1), CellIndex(0, -1)}) {
          const CellIndex n = CellIndex(i, j) + d;
          if (!walls.Contains(n) || walls.at(n)) continue;
          if (AnyNear(map_free, w.CellCenter(n), tol)) {
            seen_face = true;
            break;
          }
        }
        if (!seen_face) continue;
      } else if (!AnyNear(map_free, c, tol + cell)) {
        continue;
      }
      ++a.observed_walls;
      a.recalled_walls += AnyNear(map_obstacles, c, tol);
    }
  return a;
}

}  // namespace cartomatic::evaluation
