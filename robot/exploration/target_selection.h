// The one decision every robot makes each time it needs a new goal (paper §V:
// "each robot autonomously decides its next target when it has reached the
// previous one. This decision is based on the robot current available
// information"): frontiers on the map it has, minus the ones it recently
// failed to reach, allocated by the chosen strategy.
//
// A pure function of its inputs: the simulator (exploration_sim.h) and the
// robot node call the same code.
#ifndef CARTOMATIC_ROBOT_EXPLORATION_TARGET_SELECTION_H_
#define CARTOMATIC_ROBOT_EXPLORATION_TARGET_SELECTION_H_

#include <optional>
#include <span>
#include <vector>

#include "robot/exploration/allocator.h"
#include "robot/exploration/cost_matrix.h"
#include "robot/exploration/frontier_blacklist.h"
#include "robot/exploration/frontiers.h"
#include "robot/exploration/minpos_ranks.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::exploration {

struct TargetSelectionOptions {
  FrontierOptions frontiers;  // Frontier detection (minimum cluster size).
  // A robot cell that is not passable (parked inside the inflation) is moved to
  // the nearest passable cell within this distance (m); farther, the robot
  // reaches nothing.
  double snap_radius = 0.3;
  // Fill C with one wavefront per robot (exact everywhere, the same ranks and
  // choices as the paper's frontier wavefronts, cost_matrix.h) and hand it to
  // the allocator. false: the allocator computes what it needs itself (MinPos
  // then uses AllocatorOptions::minpos_costs, nearest a single wavefront).
  bool robot_wavefront_costs = true;
  // With robot_wavefront_costs: keep the robot wavefronts in the snapshot
  // (TargetSelectionSnapshot::robot_waves), e.g. to extract the chosen path
  // from the own robot's wave instead of propagating another one.
  bool keep_robot_wavefronts = false;
  // MinPos only: instead of n robot wavefronts, one pruned wavefront keeping
  // each cell's K nearest robots (minpos_ranks.h, K = this; 0 = off). The
  // snapshot then holds a partial matrix; a decision it cannot settle exactly
  // (best rank >= K) falls back to the full matrix, so the choices are the
  // same. Overrides robot_wavefront_costs and keep_robot_wavefronts; other
  // allocators get the full matrix. Issue 17 §2.
  int minpos_pruned_labels = 0;
};

struct TargetChoice {
  Frontier frontier;       // The chosen frontier (a copy); frontier.target is the goal cell.
  Assignment assignment;   // Index into the non-blacklisted frontiers, cost (m), rank.
  int frontiers_seen = 0;  // Reachable frontiers detected, before the blacklist.
};

// Detects frontiers on `map`, drops blacklisted ones, fills the cost matrix the
// allocator needs and asks it. robot_cells: every robot's cell in `map` (the
// deciding robot's included, at index `own`), snapped to the passable mask as
// described at snap_radius. Everything is borrowed for the call.
// Errors: kNotFound when no reachable, non-blacklisted frontier is left (the
// message says how many were blacklisted); kInvalidArgument for an `own`
// outside robot_cells.
Result<TargetChoice> ChooseTarget(const ExplorationMap& map, std::span<const CellIndex> robot_cells,
                                  int own, const FrontierBlacklist& blacklist, Time now,
                                  const FrontierAllocator& allocator,
                                  const TargetSelectionOptions& options = {});

// The part of ChooseTarget that does not depend on the deciding robot: robots
// deciding on the same map and positions (several robots in one simulation
// step) compute it once. ChooseTarget(map, cells, own, ...) is exactly
// ChooseTarget(map, PrepareTargetSelection(map, cells), own, ...).
struct TargetSelectionSnapshot {
  std::vector<CellIndex> robot_cells;  // Snapped to the passable mask (snap_radius).
  std::vector<Frontier> frontiers;     // Reachable frontiers, before any blacklist.
  std::optional<CostMatrix> costs;     // Robots x frontiers, with robot_wavefront_costs.
  std::vector<Wavefront> robot_waves;  // One per robot, with keep_robot_wavefronts.
  bool robot_wavefront_costs = true;   // The option it was prepared with.
  // With minpos_pruned_labels: the pruned passes (K, 2K, ... up to 4) and
  // the full matrix, filled lazily by ChooseTarget as decisions need them, so
  // the robots deciding on one snapshot share them. Not safe for concurrent
  // ChooseTarget calls on the same snapshot.
  mutable std::vector<MinPosPartialCosts> minpos_passes;
  mutable std::optional<CostMatrix> full_costs;
};
TargetSelectionSnapshot PrepareTargetSelection(const ExplorationMap& map,
                                               std::span<const CellIndex> robot_cells,
                                               const TargetSelectionOptions& options = {});

// REQUIRES: snapshot prepared on `map` (borrowed for the call).
Result<TargetChoice> ChooseTarget(const ExplorationMap& map,
                                  const TargetSelectionSnapshot& snapshot, int own,
                                  const FrontierBlacklist& blacklist, Time now,
                                  const FrontierAllocator& allocator);

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_TARGET_SELECTION_H_
