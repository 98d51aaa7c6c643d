// Ray casting against a static wall grid: the simulated LIDAR and ultrasonic
// sensors (robot/sim) and line-of-sight queries.
//
// Exactness: a ray stops at the first wall cell on its exact grid traversal
// (Amanatides & Woo, "A fast voxel traversal algorithm for ray tracing",
// Eurographics 1987), so it never slips through a one-pixel diagonal wall.
// Cells outside the grid count as walls (the world is closed).
//
// Cast is CastExact with provably free stretches skipped ("sphere tracing" on
// a per-cell clearance). To make the skip bit-exact rather than merely
// geometrically right, the traversal never accumulates its crossing
// parameters: the parameter of the next cell edge is recomputed from the
// integer edge coordinate, so every decision depends only on (origin,
// direction, current cell) and the traversal can be resumed at any cell of the
// chain with exactly the state CastExact would have there.
#ifndef CARTOMATIC_SHARED_CORE_RAY_CASTING_H_
#define CARTOMATIC_SHARED_CORE_RAY_CASTING_H_

#include <cstdint>
#include <span>
#include <vector>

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

  // Plain exact traversal, one cell at a time (the reference). An origin
  // outside the grid is inside a wall: range 0, hit, cell = the origin's cell.
  // REQUIRES: max_range >= 0.
  RayHit CastExact(const Eigen::Vector2d& origin, double angle, double max_range) const;

  // Same result as CastExact (bit for bit), faster: jumps along the ray by the
  // clearance of the current cell while far from walls, steps exactly near them.
  // REQUIRES: max_range >= 0.
  RayHit Cast(const Eigen::Vector2d& origin, double angle, double max_range) const;

  // A whole scan: beam k at angle start_angle + k * increment (world frame).
  // ranges.size() beams are written; beam k is Cast(origin, that angle, max_range).range.
  void CastScan(const Eigen::Vector2d& origin, double start_angle, double increment,
                double max_range, std::span<float> ranges) const;

  // A lower bound, in cells, on the distance from any point of cell c (closed
  // square) to any wall cell or to the outside of the grid, rounded down to a
  // quarter cell and capped at 63.25; negative for walls and cells outside
  // the grid. Exposed for tests.
  float Clearance(const CellIndex& c) const;

 private:
  // What a ray needs of its origin, shared by the beams of a scan.
  struct RayStart {
    Eigen::Vector2d origin;  // World.
    Eigen::Vector2d grid;    // Grid coordinates.
    CellIndex cell;
    bool inside;  // The cell is in the grid.
  };
  RayStart Start(const Eigen::Vector2d& origin) const;
  // What a ray needs of its angle.
  struct Beam {
    Eigen::Vector2d dir;  // Unit; components below 1e-300 are zero.
    Eigen::Vector2d inv;  // 1 / dir, 0 where dir is 0.
    CellIndex last;       // The end point's cell.
  };
  Beam MakeBeam(const RayStart& start, double angle, double max_range) const;
  // REQUIRES: start.inside, max_range >= 0.
  template <bool kJump>
  RayHit Trace(const RayStart& start, const Beam& beam, double max_range) const;
  // MakeBeam and Trace<true> of 8 beams at once in AVX2 lanes (two groups of
  // 4), each lane computing exactly the scalar values and taking exactly the
  // scalar decisions (ray_casting.cpp); ranges[k] = the range of the beam of
  // direction (dir_x[k], dir_y[k]). REQUIRES: start.inside, the CPU has AVX2.
  void TraceEight(const RayStart& start, const double* dir_x, const double* dir_y, double max_range,
                  float* ranges) const;

  Grid2D<uint8_t> walls_;
  double max_length_ = 0.0;  // Metres; longer rays leave the grid.
  // Both grids below are padded with a one-cell ring of walls around the map,
  // so the traversal needs no bounds check: a ray that starts inside stops at
  // the ring at the latest. Index of cell (i, j): (j + 1) * stride_ + i + 1.
  int stride_ = 0;
  std::vector<uint8_t> padded_walls_;  // Non-zero = wall (CastExact).
  std::vector<uint8_t> clearance_;     // Clearance() coded in a byte (Cast).
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_RAY_CASTING_H_
