// The static world of the simulator: a closed floor plan made of wall cells.
//
// Built from a core occupancy grid (map_tiles.h encoding: 0..100 = occupancy
// percent, 255 = unknown). Occupied cells (>= kWallOccupancy, i.e. above ROS
// map_server's default occupied_thresh of 0.65) and unknown cells are walls, and
// so is everything outside the grid: robots and rays can never leave the
// building.
#ifndef CARTOMATIC_ROBOT_SIM_WORLD_H_
#define CARTOMATIC_ROBOT_SIM_WORLD_H_

#include <cstdint>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/pose2.h"
#include "shared/core/ray_casting.h"
#include "shared/core/status.h"

namespace cartomatic::sim {

inline constexpr uint8_t kWallOccupancy = 65;
inline constexpr uint8_t kUnknownOccupancy = 255;

inline bool IsWallValue(uint8_t occupancy) { return occupancy >= kWallOccupancy; }

// The wall mask of an occupancy grid: 1 = wall, 0 = free.
Grid2D<uint8_t> WallMask(const Grid2D<uint8_t>& occupancy);

// DefaultStartPoint: the inside must hold this share of the free cells.
inline constexpr double kMinInsideFraction = 0.2;

struct StartAreaOptions {
  double spacing = 0.6;         // Distance between neighbouring robots (m), contest start area.
  double body_side = 0.25;      // Robot footprint side (m), MiniRex.
  double margin = 0.10;         // Free space kept around each footprint (m), any heading.
  double heading = 0.0;         // Common heading of the robots (rad, world frame).
  double search_radius = 15.0;  // How far from the requested point to look (m).
  // Issue 17 §6, the default start without a point: openings narrower than
  // this (m) close the building off from its surroundings (DefaultStartPoint).
  double surroundings_gap = 1.2;
};

// Immutable after construction; safe for concurrent use.
class World {
 public:
  // REQUIRES: occupancy has at least one cell.
  explicit World(Grid2D<uint8_t> occupancy);

  World(const World&) = delete;
  World& operator=(const World&) = delete;
  World(World&&) = default;
  World& operator=(World&&) = default;

  const MapLimits& limits() const { return occupancy_.limits(); }
  // The floor plan as given (for rendering and evaluation).
  const Grid2D<uint8_t>& occupancy() const { return occupancy_; }
  // Exact ray casting against the wall mask (walls() is the mask).
  const RayCaster& ray_caster() const { return ray_caster_; }

  // Outside the grid counts as wall.
  bool IsWall(const CellIndex& c) const { return ray_caster_.IsWall(c); }
  bool IsWall(const Eigen::Vector2d& p) const { return IsWall(limits().WorldToCell(p)); }

  // A lower bound on the distance (m) from p to the nearest wall cell or the
  // grid border; 0 in a wall. Within sqrt(2) cells of the exact value.
  double Clearance(const Eigen::Vector2d& p) const;

  // True when a square body (side `side`, centred on `pose`) overlaps any wall
  // cell. Exact: every cell under the square is tested, so one-pixel walls
  // count, diagonal ones included.
  bool SquareHitsWall(const Pose2& pose, double side) const;

  // The free point nearest to `near` (breadth-first over free cells) whose
  // clearance is at least `clearance`. NOT_FOUND within options.search_radius.
  Result<Eigen::Vector2d> NearestClearPoint(const Eigen::Vector2d& near, double clearance,
                                            double search_radius) const;

  // The contest start area: n poses on a grid with options.spacing between
  // neighbours, all facing options.heading, each footprint clear of walls by
  // options.margin at any heading, neighbours in line of sight. The layout is
  // centred as close to `near` as possible (breadth-first from it, so the result
  // is deterministic); it prefers one row of n side by side and falls back to
  // fewer columns (more rows) where the space is narrow. Order: row by row from
  // the front, left to right within a row. NOT_FOUND when nothing fits.
  Result<std::vector<Pose2>> StartArea(int n, const Eigen::Vector2d& near,
                                       const StartAreaOptions& options = {}) const;
  // Same, from DefaultStartPoint(options.surroundings_gap).
  Result<std::vector<Pose2>> StartArea(int n, const StartAreaOptions& options = {}) const;

  // The point of largest clearance (lowest cell index on ties).
  Eigen::Vector2d MostClearPoint() const;

  // Issue 17 §6: where the robots start when nobody says. A floor plan drawn
  // with the building's surroundings (free space out to the image border)
  // can have its most open point outside the building; so the surroundings
  // are taken out first: the free cells reached from the image border
  // through openings at least `gap` m wide (a 4-connected flood over cells
  // farther than gap / 2 from any wall; doors narrower than `gap` stop it),
  // grown by gap / 2 over free cells. Of the rest, the largest 4-connected
  // free region (the building) gives its point of largest clearance (lowest
  // cell index on ties). MostClearPoint() when the region holds less than
  // kMinInsideFraction of the free cells (a plan of obstacles in open
  // ground, whose outlines enclose small pockets) or there is none.
  Eigen::Vector2d DefaultStartPoint(double gap = 1.2) const;
  // The surroundings of DefaultStartPoint(gap) as a mask (1 = outside).
  Grid2D<uint8_t> Surroundings(double gap = 1.2) const;

 private:
  bool FitsLayout(const std::vector<Pose2>& poses, double needed_clearance) const;

  Grid2D<uint8_t> occupancy_;
  RayCaster ray_caster_;
  // Per cell, distance (cells) from its centre to the nearest wall cell centre
  // or to the outside of the grid.
  Grid2D<float> clearance_cells_;
};

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_WORLD_H_
