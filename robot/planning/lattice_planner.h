// 4D A* trajectory planning (paper §VI): A* over the state lattice (x, y, θ, v)
// of motion_primitives.h, with the 2D wavefront distance to the goal as the
// heuristic ("the originality of our trajectory planning is that we use the
// already computed 2D wavefront propagation as heuristic") and a penalty on
// states near obstacles "inversely proportional to its distance to the closest
// obstacle". Algorithm, formulas and benchmark: docs/planning.md.
#ifndef CARTOMATIC_ROBOT_PLANNING_LATTICE_PLANNER_H_
#define CARTOMATIC_ROBOT_PLANNING_LATTICE_PLANNER_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robot/planning/free_space_heuristic.h"
#include "robot/planning/heading_bound.h"
#include "robot/planning/motion_primitives.h"
#include "robot/planning/trajectory.h"
#include "shared/core/distance_map.h"
#include "shared/core/grid2d.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::planning {

enum class Heuristic {
  kNone,       // Dijkstra over the lattice (the paper's "no heuristics").
  kEuclidean,  // Straight-line distance / top speed.
  kWavefront,  // 2D wavefront distance from the goal / top speed (paper §VI).
};
std::string_view HeuristicName(Heuristic heuristic);

struct LatticePlannerOptions {
  LatticeOptions lattice;  // Resolution, headings, speeds, primitives, drive limits.
  // The robot's centre must stay this far from every obstacle cell centre (m):
  // the 0.177 m circumradius of the 0.25 m square body (clear at any heading)
  // plus 0.023 m for measuring between cell centres.
  double inflation_radius = 0.20;
  // Obstacle penalty, seconds added per second spent at distance d (m) from
  // the nearest obstacle: penalty_weight * max(0, 1/d - 1/penalty_distance).
  double penalty_weight = 0.1;         // m; a second at d = 0.2 m costs 1.3 s, at 0.3 m 1.13 s.
  double penalty_distance = 0.5;       // m; no penalty farther than this.
  int64_t max_expansions = 2'000'000;  // Expansion budget per Plan call.
  // Wall-time cap per Plan call (the wavefront included). Off by default
  // (issue 17 §3): the budget is max_expansions, so a plan does not depend on
  // the machine's speed or load; benchmarks may set one.
  Duration time_budget = Duration::max();
  // h multiplier (weighted A*): the cost found is at most this times the
  // lattice optimum. 1 = optimal; 1.5 expands ~80x fewer states on the office
  // benchmark for +8% cost and +4% travel time (docs/planning.md).
  double heuristic_weight = 1.5;
  // Divide the wavefront distance by 1.0824, its worst excess over the
  // Euclidean length (8-connected steps vs a 26.6° line), for a strictly
  // admissible heuristic. Off: the paper's distance / top speed, whose cost is
  // within 8.2% of the optimum and which expands far fewer states.
  bool octile_correction = false;
  // Issue 17 §2: also bound h below by the obstacle-free lattice cost within
  // this many lattice cells of the goal (free_space_heuristic.h, the Hybrid-A*
  // table): accounts for heading, speed and braking near the goal. Admissible,
  // so weight 1 stays optimal. 0 = off (the paper's heuristic alone).
  int free_space_table_radius = 0;
  // Issue 17 §2: also bound h below by the cost-to-go of the lattice relaxed
  // to (cell, heading) (heading_bound.h): turns, walls and the penalty at any
  // distance, computed lazily per plan. Admissible and consistent, so weight 1
  // stays optimal. kWavefront only.
  bool heading_bound = false;
};

// Least time (s) to travel `distance` from `speed` and stop, with |dv/dt| <=
// acceleration and speed <= top_speed: the heuristics' time bound for a path
// length (admissible: it ignores turns and obstacles).
double MinTravelTime(double distance, double speed, double top_speed, double acceleration);

// Occupancy (core encoding: 0..100 %, 255 unknown) -> obstacle mask for the
// planner's distance map: non-zero where a cell is not known free
// (value > free_threshold, unknown included). The planner only plans through
// known free space.
Grid2D<uint8_t> PlanningObstacles(const Grid2D<uint8_t>& occupancy, uint8_t free_threshold = 25);

struct PlanRequest {
  Pose2 start;
  double start_speed = 0.0;  // m/s, rounded to the nearest lattice speed.
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  std::optional<double> goal_heading;  // If set, arrive with the nearest lattice heading.
};

// Every way a plan can fail, in one place (style guide §4).
enum class PlanOutcome {
  kOk,
  kStartOccupied,   // The start is off the map or inside the inflated obstacles.
  kGoalOccupied,    // The goal is off the map or inside the inflated obstacles.
  kNoPath,          // The search space from the start is exhausted.
  kBudgetExceeded,  // max_expansions or time_budget ran out first.
};
std::string_view PlanOutcomeName(PlanOutcome outcome);

struct PlanStats {
  int64_t expansions = 0;          // States popped and expanded.
  int64_t generated = 0;           // Successors that passed the collision check.
  double search_ms = 0.0;          // A* alone.
  double wavefront_ms = 0.0;       // Heuristic wavefront (kWavefront only), reported apart.
  int64_t wavefront_cells = 0;     // Cells the wavefront settled.
  int64_t heading_expansions = 0;  // States the heading bound's backward search closed.
  int64_t reevaluations = 0;       // Pops put back with a larger heading bound.
  double total_ms = 0.0;           // Everything in Plan.
};

struct PlanResult {
  PlanOutcome outcome = PlanOutcome::kOk;
  std::string message;    // Names the failing input ("goal (3.20, 1.00) is ...").
  Trajectory trajectory;  // Empty unless ok(); starts at rest unless start_speed > 0.
  double cost = 0.0;      // Travel time + obstacle penalty (s).
  PlanStats stats;

  bool ok() const { return outcome == PlanOutcome::kOk; }
  // The outcome as a Status: kFailedPrecondition (start/goal occupied),
  // kNotFound (no path), kDeadlineExceeded (budget).
  Status status() const;
};

// Plans on one map. Construction precomputes the lattice, the primitives and
// per-cell obstacle classes (O(map cells)); each Plan reuses search buffers,
// so Plan is not const and the planner is not thread-safe: one planner per
// planning thread. Deterministic: the same inputs give the same trajectory.
class LatticePlanner {
 public:
  // distance_map: distance to the nearest obstacle (e.g. from
  // PlanningObstacles), copied; REQUIRES max_distance() >= inflation_radius.
  // Cells outside it are obstacles. clock: for the time budget and the
  // timings, borrowed (must outlive the planner); nullptr = a WallClock.
  // REQUIRES: ValidateLatticeOptions(options.lattice).ok().
  LatticePlanner(const DistanceMap& distance_map, const LatticePlannerOptions& options,
                 const Clock* clock = nullptr);
  LatticePlanner(const LatticePlanner&) = delete;  // Owns large buffers; may own its clock.
  LatticePlanner& operator=(const LatticePlanner&) = delete;

  PlanResult Plan(const PlanRequest& request, Heuristic heuristic);

  // The lattice cells whose centre the robot may occupy (non-zero).
  const Grid2D<uint8_t>& passable() const { return passable_; }
  // Whether a point (m) is clear of the inflated obstacles (the collision test).
  bool IsClear(const Eigen::Vector2d& point) const;
  const MotionPrimitiveSet& primitives() const { return primitives_; }
  // The grids the heading bound reads (for tests and tools; borrowed from this planner).
  HeadingBoundGrids heading_bound_grids() const;
  const LatticePlannerOptions& options() const { return options_; }

 private:
  struct Node {  // 16 bytes: the search reads nodes at random, so keep them small.
    double g;
    uint32_t parent;    // Node index; kNoNode for the start.
    int16_t primitive;  // From the parent; -1 for the start.
    bool closed;
  };

  struct OpenEntry {
    double f;
    double g;
    uint32_t node;
  };

  // Nearest passable lattice cell centre within one cell of p (the
  // containing cell first).
  std::optional<CellIndex> SnapToLattice(const Eigen::Vector2d& p) const;
  // Collision test and penalty of primitive from cell; nullopt if it hits.
  std::optional<double> PrimitiveCost(const CellIndex& cell, const MotionPrimitive& p) const;
  uint32_t FindOrAddNode(uint32_t state);
  uint32_t StateOf(uint32_t node) const;
  Trajectory Reconstruct(uint32_t goal_node) const;

  LatticePlannerOptions options_;
  const Clock* clock_;
  std::optional<WallClock> own_clock_;
  MotionPrimitiveSet primitives_;
  std::shared_ptr<const FreeSpaceCostTable> free_space_;  // Null when the option is 0.
  std::unique_ptr<HeadingBound> heading_bound_;           // Null unless options.heading_bound.
  Grid2D<float> fine_distance_;                           // Metres, the distance map's resolution.
  MapLimits lattice_limits_;
  Grid2D<uint8_t> passable_;       // Centre clear of the inflated obstacles.
  Grid2D<uint8_t> wave_passable_;  // Relaxed by half a cell diagonal for the heuristic.
  Grid2D<uint8_t> cell_class_;     // kClear / kMixed / kBlocked over the cell's area.
  Grid2D<float> penalty_rate_;     // Penalty seconds per second at the cell centre.

  // Search buffers, reused across calls. Nodes come in blocks of one cell's
  // states (every heading and speed), found through a dense per-cell index
  // valid for one generation (cell_stamp_), so a new search starts without
  // clearing it and the states of neighbouring cells are close in memory.
  std::vector<Node> nodes_;
  std::vector<OpenEntry> open_;
  std::vector<uint32_t> cell_block_;  // First node of the cell's block.
  std::vector<uint32_t> block_cell_;  // The lattice cell of each block.
  std::vector<uint32_t> cell_stamp_;  // generation_ when the block is valid.
  std::vector<double> h_cache_;       // Per block and speed: the distance bound (s), NaN = not yet.
  uint32_t generation_ = 0;
};

}  // namespace cartomatic::planning

#endif  // CARTOMATIC_ROBOT_PLANNING_LATTICE_PLANNER_H_
