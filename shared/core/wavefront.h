// Wavefront propagation (Barraquand, Langlois & Latombe 1991, the paper's
// ref. [2]): path distances over a grid from a set of source cells, 8-connected
// with diagonal steps of sqrt(2) cells. MinPos (paper §V) propagates one from
// each frontier, stopped at the computing robot; the 4D A* planner (§VI) uses
// one from the goal as its heuristic.
#ifndef CARTOMATIC_SHARED_CORE_WAVEFRONT_H_
#define CARTOMATIC_SHARED_CORE_WAVEFRONT_H_

#include <cstdint>
#include <limits>
#include <optional>
#include <span>

#include "shared/core/grid2d.h"

namespace cartomatic {

struct WavefrontOptions {
  bool eight_connected = true;  // Diagonal steps (cost sqrt(2) cells); false = 4-connected.
  // Stop once every cell closer than this (m) is final; +inf = whole component.
  double max_distance = std::numeric_limits<double>::infinity();
};

// The distance field. Immutable after construction.
class Wavefront {
 public:
  static constexpr float kUnreached = std::numeric_limits<float>::infinity();

  // passable: non-zero = the robot's centre may be there (free space already
  // inflated by the robot's radius). Sources that are not passable or outside
  // the grid are ignored. If stop_at is given, propagation stops as soon as
  // that cell is final: then every cell strictly closer to the sources than
  // stop_at has its exact distance and farther cells may read kUnreached
  // (paper §V: "the propagation of a wavefront is stopped when it encounters
  // its location").
  static Wavefront Propagate(const Grid2D<uint8_t>& passable, std::span<const CellIndex> sources,
                             const WavefrontOptions& options = {},
                             std::optional<CellIndex> stop_at = std::nullopt);

  // Path distance in metres (kUnreached if not reached or outside the grid).
  float Distance(const CellIndex& c) const { return distance_.ValueOr(c, kUnreached); }
  const Grid2D<float>& distances() const { return distance_; }
  // Cells made final (popped): a measure of the work done.
  int64_t settled_cells() const { return settled_; }

 private:
  Grid2D<float> distance_;
  int64_t settled_ = 0;
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_WAVEFRONT_H_
