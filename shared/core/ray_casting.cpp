#include "shared/core/ray_casting.h"

#include <cmath>

#include "shared/core/grid_traversal.h"

namespace cartomatic {

RayCaster::RayCaster(Grid2D<uint8_t> walls) : walls_(std::move(walls)) {}

RayHit RayCaster::CastExact(const Eigen::Vector2d& origin, double angle, double max_range) const {
  const MapLimits& l = walls_.limits();
  const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d g0 = l.WorldToGrid(origin);
  const Eigen::Vector2d g1 = l.WorldToGrid(origin + max_range * dir);
  RayHit result{max_range, false, CellIndex(0, 0)};
  TraverseGridSegment(g0, g1, [&](const CellIndex& c) {
    if (!IsWall(c)) return true;
    // Entry distance: the largest of the two slab entry parameters.
    double t = 0.0;
    for (int k = 0; k < 2; ++k) {
      if (dir[k] == 0.0) continue;
      const double edge = dir[k] > 0 ? c[k] : c[k] + 1.0;
      t = std::max(t, (edge - g0[k]) / dir[k]);
    }
    result = RayHit{std::min(max_range, t * l.resolution()), true, c};
    return false;
  });
  return result;
}

RayHit RayCaster::Cast(const Eigen::Vector2d& origin, double angle, double max_range) const {
  return CastExact(origin, angle, max_range);
}

void RayCaster::CastScan(const Eigen::Vector2d& origin, double start_angle, double increment,
                         double max_range, std::span<float> ranges) const {
  for (size_t k = 0; k < ranges.size(); ++k) {
    ranges[k] = static_cast<float>(Cast(origin, start_angle + k * increment, max_range).range);
  }
}

}  // namespace cartomatic
