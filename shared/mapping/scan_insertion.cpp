#include "shared/mapping/scan_insertion.h"

#include <algorithm>
#include <cmath>

#include "shared/core/grid_traversal.h"

namespace cartomatic::mapping {
namespace {

// Returns this close to each other belong to one surface (m²).
constexpr double kNeighbourDistance2 = 0.25 * 0.25;

// Updates of one scan, with the flips recorded where asked.
class Inserter {
 public:
  Inserter(OccupancyGrid* grid, ObstacleChanges* changes) : grid_(grid), changes_(changes) {}

  // A miss in every cell from `origin` to `end` (exact traversal), the end
  // cell excluded; cells outside the grid are skipped.
  void ClearTo(const Eigen::Vector2d& origin, const Eigen::Vector2d& end) {
    const MapLimits& l = grid_->limits();
    const CellIndex end_cell = l.WorldToCell(end);
    TraverseWorldSegment(l, origin, end, [&](const CellIndex& c) {
      if ((c == end_cell).all()) return false;
      if (l.Contains(c)) Record(grid_->ApplyMiss(c), c);
      return true;
    });
  }

  // A hit in the cell of `end`, if it is in the grid.
  void HitAt(const Eigen::Vector2d& end) {
    const CellIndex c = grid_->limits().WorldToCell(end);
    if (grid_->limits().Contains(c)) Record(grid_->ApplyHit(c), c);
  }

 private:
  void Record(ObstacleFlip flip, const CellIndex& c) {
    if (changes_ != nullptr) changes_->Record(flip, c);
  }

  OccupancyGrid* grid_;
  ObstacleChanges* changes_;
};

}  // namespace

ScanRays ComputeScanRays(const Pose2& sensor, const LaserScan& scan,
                         const ScanInsertionOptions& options) {
  ScanRays out;
  out.origin = sensor.translation();
  out.lo = out.hi = out.origin;
  out.rays.reserve(scan.ranges.size());
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    const float range = scan.ranges[k];
    if (!(range >= scan.range_min)) continue;  // Also drops NaN.
    const bool hit = scan.IsReturn(k) && range <= options.max_insert_range;
    const double r = hit ? range : std::min<double>(options.clear_range, range);
    const double a = scan.BeamAngle(k);
    const Eigen::Vector2d end = sensor * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
    out.lo = out.lo.cwiseMin(end);
    out.hi = out.hi.cwiseMax(end);
    out.rays.push_back({end, hit});
  }
  return out;
}

void ObstacleChanges::Record(ObstacleFlip flip, const CellIndex& cell) {
  if (flip == ObstacleFlip::kBecameObstacle) became_obstacle.push_back(cell);
  if (flip == ObstacleFlip::kStoppedBeingObstacle) stopped_being_obstacle.push_back(cell);
}

void ObstacleChanges::Shift(const CellIndex& by) {
  for (CellIndex& c : became_obstacle) c += by;
  for (CellIndex& c : stopped_being_obstacle) c += by;
}

bool InsertScanRays(const ScanRays& rays, const ScanInsertionOptions& options, OccupancyGrid* grid,
                    ObstacleChanges* changes) {
  // Grow once for the whole scan.
  const CellIndex offset = GlobalCellOffset(grid->limits());
  bool grew = grid->GrowToInclude(rays.lo, options.grow_margin);
  grew = grid->GrowToInclude(rays.hi, options.grow_margin) || grew;
  if (grew && changes != nullptr) changes->Shift(offset - GlobalCellOffset(grid->limits()));

  // Without gaps or range caps a return clears up to its own cell (the plain
  // inverse sensor model), with no arithmetic on its end point.
  const bool plain = options.hit_free_gap <= 0.0 && options.grazing_free_cells <= 0.0 &&
                     options.max_free_range >= options.max_insert_range &&
                     options.max_hit_range >= options.max_insert_range;
  const double cells = options.grazing_free_cells * grid->limits().resolution();
  const std::vector<ScanRays::Ray>& r = rays.rays;
  Inserter insert(grid, changes);
  for (size_t k = 0; k < r.size(); ++k) {
    if (!r[k].hit) {
      insert.ClearTo(rays.origin, r[k].end);
      continue;
    }
    if (plain) {
      insert.ClearTo(rays.origin, r[k].end);
      insert.HitAt(r[k].end);
      continue;
    }
    const Eigen::Vector2d d = r[k].end - rays.origin;
    const double length = d.norm();
    if (length > options.max_hit_range) {  // Clear the near part only.
      const double free_length = std::min(options.max_hit_range, options.max_free_range);
      insert.ClearTo(rays.origin, rays.origin + d * (free_length / length));
      continue;
    }
    double gap = options.hit_free_gap;
    if (cells > 0.0 && k > 0 && k + 1 < r.size() && r[k - 1].hit && r[k + 1].hit &&
        (r[k - 1].end - r[k].end).squaredNorm() < kNeighbourDistance2 &&
        (r[k + 1].end - r[k].end).squaredNorm() < kNeighbourDistance2) {
      // The surface's direction from the neighbouring returns; the beam is
      // within `cells` of it for cells / sin(angle) before the end.
      const Eigen::Vector2d t = r[k + 1].end - r[k - 1].end;
      const double sin_angle =
          std::abs(d.x() * t.y() - d.y() * t.x()) / std::max(1e-9, length * t.norm());
      gap = std::max(gap, cells / std::max(sin_angle, 1e-3));
    }
    gap = std::min(gap, options.max_free_gap);
    const double free_length = std::min(length - gap, options.max_free_range);
    if (free_length > 0.0) insert.ClearTo(rays.origin, rays.origin + d * (free_length / length));
    insert.HitAt(r[k].end);
  }
  return grew;
}

bool InsertScan(const Pose2& sensor, const LaserScan& scan, const ScanInsertionOptions& options,
                OccupancyGrid* grid, ObstacleChanges* changes) {
  return InsertScanRays(ComputeScanRays(sensor, scan, options), options, grid, changes);
}

}  // namespace cartomatic::mapping
