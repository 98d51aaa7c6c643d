#include "robot/evaluation/map_agreement.h"

#include <cmath>

#include "shared/core/map_tiles.h"

namespace cartomatic::evaluation {

MapAgreement CompareMaps(const Grid2D<uint8_t>& a, const Grid2D<uint8_t>& b,
                         const MapAgreementOptions& options) {
  MapAgreement r;
  const MapLimits& la = a.limits();
  const MapLimits& lb = b.limits();
  const int reach = static_cast<int>(std::ceil(options.wall_tolerance / lb.resolution()));
  const double tol2 = options.wall_tolerance * options.wall_tolerance;
  auto occupied = [&](uint8_t v) { return v != kUnknownCell && v >= options.occupied_percent; };
  for (int j = 0; j < la.height(); ++j) {
    for (int i = 0; i < la.width(); ++i) {
      const uint8_t va = a.at(i, j);
      if (va == kUnknownCell) continue;
      const Eigen::Vector2d p = la.CellCenter(CellIndex(i, j));
      const CellIndex cb = lb.WorldToCell(p);
      if (!lb.Contains(cb)) continue;
      const uint8_t vb = b.at(cb);
      if (vb == kUnknownCell) continue;
      ++r.both_known;
      if (occupied(va) != occupied(vb)) ++r.conflicting;
      if (!occupied(va)) continue;
      ++r.a_walls;
      bool found = false;
      for (int dj = -reach; dj <= reach && !found; ++dj) {
        for (int di = -reach; di <= reach && !found; ++di) {
          const CellIndex c(cb.x() + di, cb.y() + dj);
          if (!lb.Contains(c) || !occupied(b.at(c))) continue;
          found = (lb.CellCenter(c) - p).squaredNorm() <= tol2 + 1e-12 || (di == 0 && dj == 0);
        }
      }
      if (found) ++r.matched_walls;
    }
  }
  return r;
}

}  // namespace cartomatic::evaluation
