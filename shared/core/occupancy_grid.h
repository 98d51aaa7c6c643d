// Occupancy grid in log-odds (Thrun, Burgard & Fox, "Probabilistic Robotics",
// ch. 9; the paper's reference [16]).
//
// Slam-O-matic (paper §II): "When the occupancy reaches a given threshold (half
// of the maximum value in practice) the cell is considered as an obstacle
// otherwise it is considered as a free space." Here the occupancy is the
// clamped log-odds, so a cell is an obstacle when log-odds > 0.5 * max_log_odds.
//
// The grid can grow (GrowToInclude) in whole tiles, so nobody has to guess the
// size of the building. Its origin is always a multiple of the tile size in the
// mission frame, which keeps tile keys stable as it grows.
//
// A plain grid: how scans become cell updates (shared/mapping/scan_insertion.h)
// and who follows obstacle changes (SLAM's distance map) live above it.
#ifndef CARTOMATIC_SHARED_CORE_OCCUPANCY_GRID_H_
#define CARTOMATIC_SHARED_CORE_OCCUPANCY_GRID_H_

#include <cmath>
#include <cstdint>

#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"

namespace cartomatic {

inline double ProbabilityToLogOdds(double p) { return std::log(p / (1.0 - p)); }
inline double LogOddsToProbability(double l) { return 1.0 / (1.0 + std::exp(-l)); }

struct OccupancyGridOptions {
  double hit_probability = 0.70;   // Inverse sensor model at a beam's end point.
  double miss_probability = 0.40;  // Inverse sensor model along a beam.
  double min_log_odds = -2.0;      // Clamp (p ~= 0.12), so a cell can turn occupied again.
  double max_log_odds = 3.5;       // Clamp (p ~= 0.97); obstacle above half of it.
};

enum class CellState : uint8_t { kUnknown, kFree, kOccupied };

// How one update changed a cell's obstacle state.
enum class ObstacleFlip : uint8_t { kNone, kBecameObstacle, kStoppedBeingObstacle };

// Not thread-safe; owned by one thread (the SLAM loop of a node).
class OccupancyGrid {
 public:
  // REQUIRES: limits.origin() is a multiple of resolution * kTileSize.
  OccupancyGrid(const MapLimits& limits, const OccupancyGridOptions& options = {});

  // A grid of the given resolution covering [min, max] with whole tiles.
  static OccupancyGrid Covering(double resolution, const Eigen::Vector2d& min,
                                const Eigen::Vector2d& max,
                                const OccupancyGridOptions& options = {});

  const MapLimits& limits() const { return log_odds_.limits(); }
  const OccupancyGridOptions& options() const { return options_; }

  // REQUIRES: limits().Contains(c) for the accessors below.
  bool IsKnown(const CellIndex& c) const { return known_.at(c) != 0; }
  double LogOdds(const CellIndex& c) const { return log_odds_.at(c); }
  double Probability(const CellIndex& c) const { return LogOddsToProbability(LogOdds(c)); }
  CellState State(const CellIndex& c) const {
    if (!IsKnown(c)) return CellState::kUnknown;
    return log_odds_.at(c) > obstacle_threshold_ ? CellState::kOccupied : CellState::kFree;
  }
  // Out-of-grid cells are unknown (not obstacles, not free).
  bool IsObstacle(const CellIndex& c) const {
    return limits().Contains(c) && State(c) == CellState::kOccupied;
  }
  bool IsFree(const CellIndex& c) const {
    return limits().Contains(c) && State(c) == CellState::kFree;
  }
  bool IsUnknown(const CellIndex& c) const { return !limits().Contains(c) || !IsKnown(c); }

  // Adds `delta` to the log-odds of a cell and clamps; returns how the cell's
  // obstacle state changed. REQUIRES: Contains(c).
  ObstacleFlip Update(const CellIndex& c, double delta);
  ObstacleFlip ApplyHit(const CellIndex& c) { return Update(c, hit_log_odds_); }
  ObstacleFlip ApplyMiss(const CellIndex& c) { return Update(c, miss_log_odds_); }

  // Grows the grid (in whole tiles, keeping content) so that `p` plus `margin`
  // metres around it is inside. Returns true if it grew; a cell then moves by
  // GlobalCellOffset(old limits) - GlobalCellOffset(limits()).
  bool GrowToInclude(const Eigen::Vector2d& p, double margin);

  TileTracker& tiles() { return tiles_; }
  const TileTracker& tiles() const { return tiles_; }

  // Wire encoding: probability in percent, kUnknownCell where unknown.
  Grid2D<uint8_t> Encode() const;
  // 1 where the cell is an obstacle.
  Grid2D<uint8_t> ObstacleMask() const;
  // 1 where the cell is known and free.
  Grid2D<uint8_t> FreeMask() const;

 private:
  OccupancyGridOptions options_;
  double hit_log_odds_;
  double miss_log_odds_;
  double obstacle_threshold_;
  float min_log_odds_f_;  // The clamps as stored (float), for the fast path.
  float max_log_odds_f_;
  Grid2D<float> log_odds_;
  Grid2D<uint8_t> known_;
  CellIndex global_offset_;
  TileTracker tiles_;
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_OCCUPANCY_GRID_H_
