// Distance map: for each cell, the Euclidean distance (metres, between cell
// centres) to the nearest obstacle cell, clamped at a maximum radius.
//
// Slam-O-matic (paper §II, Fig. 1) keeps it current by stamping a precomputed
// look-up table of Euclidean distances around each newly occupied cell: "Unlike
// existing algorithm [1] where the distance is approximated, the Euclidean
// distance is here pre-computed thanks to a Look-Up-Table." Both that
// incremental update and an exact full recompute (Felzenszwalb & Huttenlocher,
// "Distance Transforms of Sampled Functions", 2012) live here; a test proves
// they agree.
//
// Sub-cell hit points (optional, EnableSubCellPoints; docs/slam.md "Sub-cell
// hit points"): each obstacle cell also holds one point inside it, the mean
// of the scan hits that fell in it, and every cell within the radius holds
// the obstacle point nearest to its centre. The scan matcher then measures a
// scan point's distance to those points rather than to cell centres, so a
// wall that lies off its cells' centres no longer pulls the pose by up to half
// a cell (paper §II's distance Cd, measured to the hits the map has seen).
#ifndef CARTOMATIC_SHARED_CORE_DISTANCE_MAP_H_
#define CARTOMATIC_SHARED_CORE_DISTANCE_MAP_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "shared/core/grid2d.h"

namespace cartomatic {

// Exact squared Euclidean distance transform in cells² of a mask (non-zero =
// obstacle); cells with no obstacle anywhere get +infinity. O(cells).
Grid2D<float> SquaredDistanceTransform(const Grid2D<uint8_t>& obstacles);

// Offsets within a disc and their Euclidean distances, nearest first.
class DistanceLut {
 public:
  // REQUIRES: radius_cells >= 0.
  explicit DistanceLut(int radius_cells);
  struct Entry {
    int dx;
    int dy;
    float distance_cells;
  };
  int radius_cells() const { return radius_cells_; }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  int radius_cells_;
  std::vector<Entry> entries_;
};

// The hits that fell into one cell (world, m): their mean is the cell's
// sub-cell point, and the minor axis of their scatter its surface normal when
// the hits lie along a line (DistanceMap::AddObstacle).
struct CellHits {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  int n = 0;
  void Add(const Eigen::Vector2d& p) {
    sx += p.x(), sy += p.y(), sxx += p.x() * p.x(), sxy += p.x() * p.y(), syy += p.y() * p.y();
    ++n;
  }
  Eigen::Vector2d Mean() const { return Eigen::Vector2d(sx / n, sy / n); }
  // Zero unless at least min_hits hits whose scatter's minor/major variance
  // ratio is below max_ratio (a line, not a blob or a corner). REQUIRES: n > 0.
  Eigen::Vector2d Normal(int min_hits = 3, double max_ratio = 0.2) const;
};

// Not thread-safe; owned by the SLAM loop.
class DistanceMap {
 public:
  // An empty map (no obstacles): every cell at max_distance.
  // REQUIRES: max_distance >= resolution.
  DistanceMap(const MapLimits& limits, double max_distance);

  // (a) Exact full recompute from an obstacle mask.
  static DistanceMap ComputeExact(const Grid2D<uint8_t>& obstacles, double max_distance);

  const MapLimits& limits() const { return distance_.limits(); }
  double max_distance() const { return max_distance_; }

  // Keeps the sub-cell points from now on (before any obstacle is added).
  void EnableSubCellPoints();
  bool sub_cell_points() const { return !points_.empty(); }

  // (b) Incremental: a cell became an obstacle. Stamps the look-up table
  // around it, O(radius²). Idempotent. With sub-cell points on, `point`
  // (world, m; clamped to within half a cell of it; the cell centre when not given) is the
  // obstacle's point and `normal` (any length; zero: none) the normal of the
  // surface through it.
  void AddObstacle(const CellIndex& c);
  void AddObstacle(const CellIndex& c, const Eigen::Vector2d& point,
                   const Eigen::Vector2d& normal = Eigen::Vector2d::Zero());
  // An obstacle's point moved (more hits averaged in): the nearest points of
  // the cells around it are recomputed, as a removal recomputes distances.
  // No-op without sub-cell points or when `c` is not an obstacle.
  void MoveObstaclePoint(const CellIndex& c, const Eigen::Vector2d& point,
                         const Eigen::Vector2d& normal = Eigen::Vector2d::Zero());
  // A cell stopped being an obstacle: recomputes the disc around it from the
  // obstacles that can reach it, O(radius⁴) in the worst case but rare.
  void RemoveObstacle(const CellIndex& c);

  // Distance at a cell (max_distance outside the grid).
  float At(const CellIndex& c) const { return distance_.ValueOr(c, max_distance_f_); }
  // Bilinear interpolation between cell centres (max_distance outside).
  double Interpolate(const Eigen::Vector2d& world) const;

  const Grid2D<float>& distances() const { return distance_; }
  // With sub-cell points: per cell, the nearest obstacle point to its centre
  // as (gx, gy, nx, ny): the point in continuous grid coordinates (cell
  // (i, j) spans [i, i + 1) x [j, j + 1)) and its surface's unit normal (0, 0
  // when it has none), kPointStride floats a cell, row-major;
  // kNoNearestPoint in all four when no obstacle point lies within the radius.
  // Empty otherwise.
  static constexpr float kNoNearestPoint = -1e7f;
  static constexpr size_t kPointStride = 4;
  const std::vector<float>& nearest_points() const { return nearest_; }
  // The obstacle point of cell c (world), the cell centre if none is kept.
  Eigen::Vector2d ObstaclePoint(const CellIndex& c) const;
  Eigen::Vector2d ObstacleNormal(const CellIndex& c) const;  // Zero if none.
  bool IsObstacle(const CellIndex& c) const { return obstacles_.ValueOr(c, 0) != 0; }

  // Re-lays the map over new limits of the same resolution aligned on whole
  // cells (the occupancy grid grew), keeping content.
  void Regrid(const MapLimits& limits);

 private:
  void Stamp(const CellIndex& c, int i_min, int i_max, int j_min, int j_max);
  // The sub-cell part of Stamp: c's point into the nearest points of the window.
  void SetPoint(const CellIndex& c, const Eigen::Vector2d& point, const Eigen::Vector2d& normal);
  void StampPoint(const CellIndex& c, int i_min, int i_max, int j_min, int j_max);
  // Recomputes every window cell's nearest point from the obstacles within
  // the radius of the window (after a removal or a moved point).
  void RestampPoints(const CellIndex& c);
  size_t Index(int i, int j) const { return static_cast<size_t>(j) * limits().width() + i; }

  double max_distance_;
  float max_distance_f_;
  const DistanceLut& Lut();  // Built on first incremental update.

  std::optional<DistanceLut> lut_;
  // The LUT as a dense (2r + 1)² square of metric distances (max beyond r).
  std::vector<float> disc_;
  Grid2D<float> distance_;     // Metres.
  Grid2D<uint8_t> obstacles_;  // What has been stamped.
  // Sub-cell points (empty when off), per cell, grid coordinates as above:
  std::vector<float> points_;      // The obstacle's own point and normal (x, y, nx, ny).
  std::vector<float> nearest_;     // The nearest obstacle point to the centre, as above.
  std::vector<float> nearest_d2_;  // Its squared distance from the centre (cells²).
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_DISTANCE_MAP_H_
