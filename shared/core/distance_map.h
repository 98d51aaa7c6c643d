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

  // (b) Incremental: a cell became an obstacle. Stamps the look-up table
  // around it, O(radius²). Idempotent.
  void AddObstacle(const CellIndex& c);
  // A cell stopped being an obstacle: recomputes the disc around it from the
  // obstacles that can reach it, O(radius⁴) in the worst case but rare.
  void RemoveObstacle(const CellIndex& c);

  // Distance at a cell (max_distance outside the grid).
  float At(const CellIndex& c) const { return distance_.ValueOr(c, max_distance_f_); }
  // Bilinear interpolation between cell centres (max_distance outside).
  double Interpolate(const Eigen::Vector2d& world) const;

  const Grid2D<float>& distances() const { return distance_; }
  bool IsObstacle(const CellIndex& c) const { return obstacles_.ValueOr(c, 0) != 0; }

  // Re-lays the map over new limits of the same resolution aligned on whole
  // cells (the occupancy grid grew), keeping content.
  void Regrid(const MapLimits& limits);

 private:
  void Stamp(const CellIndex& c, int i_min, int i_max, int j_min, int j_max);

  double max_distance_;
  float max_distance_f_;
  const DistanceLut& Lut();  // Built on first incremental update.

  std::optional<DistanceLut> lut_;
  // The LUT as a dense (2r + 1)² square of metric distances (max beyond r).
  std::vector<float> disc_;
  Grid2D<float> distance_;     // Metres.
  Grid2D<uint8_t> obstacles_;  // What has been stamped.
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_DISTANCE_MAP_H_
