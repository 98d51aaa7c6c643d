// Ray casting against a static wall grid: the simulated LIDAR and ultrasonic
// sensors (robot/sim) and line-of-sight queries.
//
// Exactness: a ray stops at the first wall cell on its exact grid traversal
// (grid_traversal.h), so it never slips through a one-pixel diagonal wall.
// Cells outside the grid count as walls (the world is closed).
#ifndef CARTOMATIC_SHARED_CORE_RAY_CASTING_H_
#define CARTOMATIC_SHARED_CORE_RAY_CASTING_H_

#include <cstdint>
#include <span>

#include "shared/core/grid2d.h"

namespace cartomatic {

struct RayHit {
  double range = 0.0;  // Metres from the origin to where the ray enters the wall cell.
  bool hit = false;    // False: no wall within max_range (range == max_range).
  CellIndex cell = CellIndex(0, 0);  // The wall cell hit (valid when hit).
};

// Immutable after construction; safe for concurrent use.
class RayCaster {
 public:
  // walls: non-zero = wall. Takes the grid by value (move it in).
  explicit RayCaster(Grid2D<uint8_t> walls);

  const Grid2D<uint8_t>& walls() const { return walls_; }
  bool IsWall(const CellIndex& c) const { return walls_.ValueOr(c, 1) != 0; }

  // Plain exact traversal, one cell at a time (the reference).
  RayHit CastExact(const Eigen::Vector2d& origin, double angle, double max_range) const;

  // Same result as CastExact, faster: jumps along the ray by the clearance of
  // the distance transform while far from walls, steps exactly near them.
  RayHit Cast(const Eigen::Vector2d& origin, double angle, double max_range) const;

  // A whole scan: beam k at angle start_angle + k * increment (world frame).
  // ranges.size() beams are written.
  void CastScan(const Eigen::Vector2d& origin, double start_angle, double increment,
                double max_range, std::span<float> ranges) const;

 private:
  Grid2D<uint8_t> walls_;
  // Per cell, a lower bound (in cells) on the distance from any point of the
  // cell to the nearest wall cell: the safe jump length.
  Grid2D<float> clearance_;
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_RAY_CASTING_H_
