// Exact grid traversal of a segment (Amanatides & Woo, "A fast voxel traversal
// algorithm for ray tracing", Eurographics 1987). Every cell the segment passes
// through is visited, in order, as a 4-connected chain: a ray can never slip
// between two diagonal neighbours, so 8-connected one-pixel walls stop it.
#ifndef CARTOMATIC_SHARED_CORE_GRID_TRAVERSAL_H_
#define CARTOMATIC_SHARED_CORE_GRID_TRAVERSAL_H_

#include <cmath>
#include <cstdlib>
#include <limits>

#include "shared/core/map_limits.h"

namespace cartomatic {

// Visits the cells from the one containing `start` to the one containing `end`
// (grid coordinates, cell (i, j) spans [i, i+1) x [j, j+1)). `visit(CellIndex)`
// returns false to stop early. Cells outside the grid are visited too; the
// caller decides what they mean. Returns false if stopped early.
template <typename Visit>
bool TraverseGridSegment(const Eigen::Vector2d& start, const Eigen::Vector2d& end, Visit&& visit) {
  CellIndex cell(static_cast<int>(std::floor(start.x())), static_cast<int>(std::floor(start.y())));
  const CellIndex last(static_cast<int>(std::floor(end.x())),
                       static_cast<int>(std::floor(end.y())));
  const Eigen::Vector2d d = end - start;
  const int step_x = d.x() > 0 ? 1 : -1;
  const int step_y = d.y() > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Parametric distance (t in [0, 1]) to the first vertical / horizontal cell edge.
  double t_max_x = kInf, t_max_y = kInf, t_delta_x = kInf, t_delta_y = kInf;
  if (d.x() != 0.0) {
    t_delta_x = 1.0 / std::abs(d.x());
    t_max_x = (step_x > 0 ? (cell.x() + 1.0 - start.x()) : (start.x() - cell.x())) * t_delta_x;
  }
  if (d.y() != 0.0) {
    t_delta_y = 1.0 / std::abs(d.y());
    t_max_y = (step_y > 0 ? (cell.y() + 1.0 - start.y()) : (start.y() - cell.y())) * t_delta_y;
  }
  // The chain has exactly |di| + |dj| steps; counting them (rather than testing
  // t <= 1) keeps rounding from adding or losing a cell.
  int remaining_x = std::abs(last.x() - cell.x());
  int remaining_y = std::abs(last.y() - cell.y());
  if (!visit(cell)) return false;
  while (remaining_x > 0 || remaining_y > 0) {
    const bool step_in_x = remaining_y == 0 || (remaining_x > 0 && t_max_x < t_max_y);
    if (step_in_x) {
      cell.x() += step_x;
      t_max_x += t_delta_x;
      --remaining_x;
    } else {
      cell.y() += step_y;
      t_max_y += t_delta_y;
      --remaining_y;
    }
    if (!visit(cell)) return false;
  }
  return true;
}

// Same, with world coordinates.
template <typename Visit>
bool TraverseWorldSegment(const MapLimits& limits, const Eigen::Vector2d& start,
                          const Eigen::Vector2d& end, Visit&& visit) {
  return TraverseGridSegment(limits.WorldToGrid(start), limits.WorldToGrid(end),
                             std::forward<Visit>(visit));
}

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_GRID_TRAVERSAL_H_
