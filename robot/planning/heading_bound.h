// A heading-aware lower bound on the 4D planner's cost-to-go, valid at any
// distance from the goal (issue 17 §2; docs/planning.md, "Heading bound").
//
// The relaxed graph: states (cell, heading), the speed dropped. Each group of
// primitives with the same start heading, end heading and end offset becomes
// one edge whose cost is the least, over the group's speed variants, of the
// planner's own cost (duration + obstacle penalty) from that cell. An edge
// exists when both end cells are passable and no cell the primitive passes
// through is blocked or off the map: every primitive the planner may take is
// an edge of at most its cost, so the relaxed cost-to-go is a lower bound on
// the planner's (admissible), and being a shortest-path distance it is
// consistent. It knows the turns (in place or in arcs), the obstacle penalty
// and the walls; MinTravelTime (the speed's bound) is kept beside it by max.
//
// The bound is computed lazily, as Silver's Reverse Resumable A* (D. Silver,
// "Cooperative Pathfinding", AIIDE 2005): an A* from the goal states towards
// the start, with the consistent Euclidean bound to the start, resumed only as
// far as the planner needs. A state it closed has its exact relaxed cost. For
// one it has not, the least key K on its open list bounds it: with a
// consistent heuristic every state not yet closed has g* + lb >= K, so
// g* >= K - lb(state) (`Bound` returns the larger of that and 0). The planner
// advances the search only when it pops a state and only until the bound
// either is exact or already lifts that state's f above the one it was popped
// with, so the backward search never goes past the keys the forward search
// reaches (<= the optimal cost).
#ifndef CARTOMATIC_ROBOT_PLANNING_HEADING_BOUND_H_
#define CARTOMATIC_ROBOT_PLANNING_HEADING_BOUND_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "robot/planning/motion_primitives.h"
#include "shared/core/grid2d.h"
#include "shared/core/wavefront.h"

namespace cartomatic::planning {

// The planner's grids the relaxed graph is read from (borrowed, all on the
// lattice's limits).
struct HeadingBoundGrids {
  const Grid2D<uint8_t>* passable = nullptr;    // Non-zero: the robot's centre may be here.
  const Grid2D<uint8_t>* cell_class = nullptr;  // == blocked_class: no point of it is clear.
  uint8_t blocked_class = 2;
  const Grid2D<float>* penalty_rate = nullptr;  // Penalty seconds per second in the cell.
  // Contains every cell a clear primitive passes through (the wavefront's grid).
  const Grid2D<uint8_t>* wave_passable = nullptr;
};

class HeadingBound {
 public:
  // Precomputes the reversed edges. REQUIRES: the grids outlive this object.
  HeadingBound(const MotionPrimitiveSet& primitives, const HeadingBoundGrids& grids);
  HeadingBound(const HeadingBound&) = delete;
  HeadingBound& operator=(const HeadingBound&) = delete;

  // A new search to the goal cell (any heading if goal_heading < 0, else that
  // one) guided towards start_cell. Both REQUIRE passable cells.
  void Start(const CellIndex& goal_cell, int goal_heading, const CellIndex& start_cell);

  // A lower bound (s) on the relaxed cost from (cell, heading) to the goal,
  // +infinity if the relaxed graph cannot reach it. Advances the search until
  // the bound is exact or > `enough`; enough = -infinity never advances it.
  double Bound(const CellIndex& cell, int heading, double enough);

  // Added to the bound for a state at `speed` off the goal cell (0 on it): a
  // lower bound on the time the speed changes cost beyond the relaxed edges
  // (file comment in heading_bound.cpp, "speed excess").
  double SpeedExcess(int speed) const { return speed_excess_[speed]; }

  int64_t expansions() const { return expansions_; }  // Since Start.
  // Total relaxed edges (groups) and speed variants kept after dominance.
  int num_edges() const;
  int num_variants() const { return static_cast<int>(variants_.size()); }
  // The largest chain-to-length ratio of a moving primitive (>= 1).
  double chain_ratio() const { return chain_ratio_; }

 private:
  struct Edge {  // Reversed: from (cell + (dx, dy), end heading) back to (cell, start_heading).
    int start_heading;
    int dx;
    int dy;
    int first_variant;
    int num_variants;
  };
  struct Entry {
    double key;
    double g;
    uint32_t state;
  };

  double Lb(uint32_t cell_index) const;
  double Lb(const CellIndex& cell) const;
  void Push(uint32_t state, double g);
  void ExpandOne();
  double OpenMinKey() const;

  const MotionPrimitiveSet& primitives_;
  HeadingBoundGrids grids_;
  MapLimits limits_;
  std::vector<std::vector<Edge>> by_end_heading_;
  std::vector<int> variants_;  // Primitive ids.
  // Seconds per metre of the start's wavefront distance: 1 / (top speed x the
  // largest ratio of a primitive's cell chain (8-connected) to its length),
  // slightly shrunk against float rounding.
  double lb_scale_ = 0.0;
  double chain_ratio_ = 1.0;
  double euclid_scale_ = 0.0;  // Seconds per lattice cell of Euclidean distance.
  CellIndex start_cell_;
  std::vector<double> speed_excess_;     // By start speed.
  std::optional<Wavefront> start_wave_;  // From the start, stopped at the goal.
  float stop_distance_ = 0.0f;           // The goal's distance in it.
  // Dense over (cell, heading), valid for one generation: stamp_ is
  // 2 * generation (+1 when closed).
  std::vector<double> g_;
  std::vector<uint32_t> stamp_;
  uint32_t generation_ = 0;
  std::vector<Entry> open_;
  int64_t expansions_ = 0;
};

}  // namespace cartomatic::planning

#endif  // CARTOMATIC_ROBOT_PLANNING_HEADING_BOUND_H_
