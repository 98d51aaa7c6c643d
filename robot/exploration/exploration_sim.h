// A fast in-process multi-robot exploration simulation (issue 4; the paper's
// §V simulation behind Fig. 6): N robots with perfect poses on a ground-truth
// floor plan (robot/sim World), no dynamics, no DDS.
//
// The model, chosen to be close to the paper's simulation:
//  - One shared map (the paper's robots share their sub-sampled maps; in its
//    simulation communication is perfect): a wire-encoded grid sub-sampled
//    from the floor plan's grid (cells aligned, map_subsample x the floor
//    plan's resolution), ternary: a cell a beam crosses is free, the cell a
//    beam ends in on a wall is occupied, occupied is never cleared (noise-free
//    sensing, so there is nothing to forget).
//  - Sensing: the LIDAR's geometry (270° field of view, sim::LidarOptions) with
//    exact ray casting against the World's walls, a coarser beam increment and
//    a shorter range for speed (options). Robots do not occlude each other.
//  - Decentralised decisions: a robot without a goal calls ChooseTarget
//    (target_selection.h) with every robot's current position, in robot order.
//    A goal is given up and a new one chosen when the robot arrives, when a
//    newly mapped obstacle blocks its path, or, at the next decision tick
//    (replan_period), when the target is no longer a frontier cell (it or
//    another robot saw what lay behind it). Robots deciding in the same step
//    share one TargetSelectionSnapshot: the same result as each calling
//    ChooseTarget, computed once.
//  - Motion: the wavefront path (8-connected cell centres) at constant speed;
//    a step is time_step simulated seconds (default: one map cell at the
//    default speed, so steps are comparable to the paper's grid steps).
//    A robot that arrives with its frontier still open turns around once (the
//    270° field of view has a blind sector) and blacklists the target if that
//    does not clear it; a move that would cross a wall (a path through space
//    the map got wrong) is refused and the target blacklisted.
//  - Deterministic given the seed: the seed only draws the start positions.
#ifndef CARTOMATIC_ROBOT_EXPLORATION_EXPLORATION_SIM_H_
#define CARTOMATIC_ROBOT_EXPLORATION_EXPLORATION_SIM_H_

#include <Eigen/Core>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "robot/exploration/allocator.h"
#include "robot/exploration/frontier_blacklist.h"
#include "robot/exploration/frontiers.h"
#include "robot/exploration/target_selection.h"
#include "robot/sim/world.h"
#include "shared/core/grid2d.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/wavefront.h"

namespace cartomatic::exploration {

struct ExplorationSceneOptions {
  double robot_radius = 0.18;  // Footprint for reachability and planning (m), MiniRex.
  int map_subsample = 2;       // Shared map cell = this many floor-plan cells (paper §V).
  // Centre of the common start area; nullopt = the floor plan's most open point.
  std::optional<Eigen::Vector2d> start;
};

// What runs on one floor plan share: the world, the reachable area from the
// start point and its coverage weights. Immutable; safe for concurrent use.
class ExplorationScene {
 public:
  // FailedPrecondition when the start point is not where a robot fits.
  static Result<ExplorationScene> Create(Grid2D<uint8_t> floor_plan,
                                         const ExplorationSceneOptions& options = {});

  const sim::World& world() const { return world_; }
  const ExplorationSceneOptions& options() const { return options_; }
  const Eigen::Vector2d& start() const { return start_; }
  // evaluation::ReachableArea over the floor plan from the start point.
  const Grid2D<uint8_t>& reachable() const { return reachable_; }
  // The shared map's limits and, per map cell, the reachable cells it holds.
  const MapLimits& map_limits() const { return weights_.limits(); }
  const Grid2D<int32_t>& weights() const { return weights_; }
  int64_t reachable_cells() const { return reachable_cells_; }

 private:
  ExplorationScene(sim::World world, const ExplorationSceneOptions& options);

  sim::World world_;
  ExplorationSceneOptions options_;
  Eigen::Vector2d start_;
  Grid2D<uint8_t> reachable_;
  Grid2D<int32_t> weights_;
  int64_t reachable_cells_ = 0;
};

struct ExplorationSimOptions {
  std::string strategy = "minpos";  // "minpos", "nearest" or "greedy" (allocator.h).
  int robots = 4;                   // Team size, 1..64.
  double speed = 0.4;               // Constant speed along the path (m/s).
  double time_step = 0.2;           // Simulated seconds per step (0.08 m at 0.4 m/s).
  double max_time = 3600.0;         // The run stops here if not done (simulated s).
  double stop_coverage = 0.99;      // ... or when this fraction of the reachable area is known.
  // The shared map is kept (ExplorationSimResult::snapshots) when it first
  // knows each of these fractions of the reachable area, ascending: one run
  // gives the maps that runs stopped at each fraction would end with.
  std::vector<double> snapshot_coverage;
  double sensor_range = 10.0;                     // Beam range (m): the UTM-30LX's accurate class.
  double field_of_view = 1.5 * std::numbers::pi;  // Centred on the heading (rad): 270°.
  double beam_increment = std::numbers::pi / 180.0;  // Between beams (rad): every 4th beam.
  double start_radius = 2.0;     // Random start positions within this of the start point (m) ...
  double start_spacing = 0.5;    // ... at least this far apart (m), in line of sight of it.
  uint64_t seed = 1;             // Draws the start poses (positions and headings).
  double coverage_period = 1.0;  // Coverage curve sample period (simulated s).
  // A goal that is no longer a frontier cell is replaced at the next decision
  // tick, every this many simulated s (arrivals and blocked paths decide at
  // once; robots that found nothing retry at ticks).
  double replan_period = 1.0;
  TargetSelectionOptions selection;
  AllocatorOptions allocator;
  FrontierBlacklistOptions blacklist;
};

// Basic sanity of the options (robot count, positive times, strategy name).
Status ValidateExplorationSimOptions(const ExplorationSimOptions& options);

enum class SimEnd {
  kCoverageReached,  // stop_coverage reached.
  kNoFrontier,       // No robot has a goal and none finds a frontier.
  kTimeLimit,        // max_time.
};
std::string_view SimEndName(SimEnd end);

struct CoverageSample {
  double time = 0.0;      // Simulated s.
  double coverage = 0.0;  // Fraction of the reachable area known.
};

// The shared map when it first knew a fraction of the reachable area: the
// same map and time as a run with that stop_coverage ends with (the run is
// deterministic). A fraction never reached gets the run's final map.
struct MapSnapshot {
  double stop_coverage = 0.0;  // The fraction asked for.
  bool reached = false;        // False: the run ended short of it; map and time are its end's.
  double time = 0.0;           // Simulated s.
  Grid2D<uint8_t> map;         // Wire encoding.
};

struct ExplorationSimResult {
  std::optional<double> time_to_90;  // Simulated s to 90 % of the reachable area; nullopt: never.
  std::optional<double> time_to_99;  // ... to 99 %.
  int steps_to_90 = -1;              // The same in steps (-1: never).
  int steps_to_99 = -1;
  SimEnd end = SimEnd::kTimeLimit;
  double end_time = 0.0;  // Simulated s.
  int steps = 0;
  double final_coverage = 0.0;
  double total_distance = 0.0;          // Sum over the robots (m).
  std::vector<double> robot_distances;  // Per robot (m).
  // Per robot, the fraction of the reachable area it was the first to map
  // (the robots' shares of the work; they sum to final_coverage).
  std::vector<double> robot_discovered;
  // Of the reachable area some robot observed (a beam crossed or ended in its
  // map cell), the fraction observed by two robots or more: 0 for one robot.
  double overlap = 0.0;
  int decisions = 0;    // Successful ChooseTarget calls.
  int blacklisted = 0;  // Targets given up and blacklisted.
  std::vector<Pose2> start_poses;
  std::vector<CoverageSample> coverage;  // Every coverage_period, and the last step.
  Grid2D<uint8_t> map;                   // The final shared map (wire encoding).
  std::vector<MapSnapshot> snapshots;    // One per options.snapshot_coverage, in its order.
};

// One run. Errors: kInvalidArgument for bad options, kFailedPrecondition when
// the start poses do not fit around the start point.
Result<ExplorationSimResult> RunExplorationSim(const ExplorationScene& scene,
                                               const ExplorationSimOptions& options);

// The shortest 8-connected path over `passable` from `from` to `to` (both
// included; the same graph and costs as shared/core/wavefront.h), empty when
// there is none.
std::vector<CellIndex> ShortestPath(const Grid2D<uint8_t>& passable, const CellIndex& from,
                                    const CellIndex& to);

// The same from a wavefront already propagated from `from` alone over
// `passable` (complete, or at least up to `to`): from `from` to `to`, empty
// when `to` is not reached. Saves the second propagation.
std::vector<CellIndex> ShortestPathFromWave(const Wavefront& from_wave,
                                            const Grid2D<uint8_t>& passable, const CellIndex& to);

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_EXPLORATION_SIM_H_
