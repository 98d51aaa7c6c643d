// Frontier allocation: which frontier the deciding robot goes to next. One
// interface, three strategies (minpos_allocator.h, nearest_frontier_allocator.h,
// greedy_utility_allocator.h) and a factory by name.
//
// Decentralised as in the paper (§V): "each robot autonomously decides its
// next target when it has reached the previous one", from the map and robot
// positions it has. An allocation is a pure function of (passable grid, robot
// cells, own index, frontiers, options).
#ifndef CARTOMATIC_ROBOT_EXPLORATION_ALLOCATOR_H_
#define CARTOMATIC_ROBOT_EXPLORATION_ALLOCATOR_H_

#include <memory>
#include <span>
#include <string_view>

#include "robot/exploration/cost_matrix.h"
#include "robot/exploration/frontiers.h"
#include "shared/core/grid2d.h"
#include "shared/core/status.h"

namespace cartomatic::exploration {

// Everything is borrowed for the duration of the call.
struct AllocationInput {
  const Grid2D<uint8_t>& passable;         // ExplorationMap::passable.
  std::span<const CellIndex> robot_cells;  // Every robot's cell (NearestPassable), own included.
  int own = 0;                             // The deciding robot: an index into robot_cells.
  std::span<const Frontier> frontiers;     // DetectFrontiers, minus the blacklisted ones.
  // Optional full matrix (CostsFromRobotWavefronts over the same inputs), so
  // several decisions on the same snapshot share the wavefronts. nullptr: the
  // allocator computes what it needs.
  const CostMatrix* costs = nullptr;
};

struct Assignment {
  int frontier = -1;  // Index into AllocationInput::frontiers.
  CellIndex target;   // frontiers[frontier].target.
  float cost = 0.0f;  // Path distance from the own robot to the frontier (m).
  int rank = 0;       // Robots strictly closer to that frontier (paper's RK_ij).
};

// Implementations are immutable after construction: safe for concurrent use.
class FrontierAllocator {
 public:
  virtual ~FrontierAllocator() = default;
  virtual std::string_view name() const = 0;
  // Errors: kNotFound ("no frontier ...") when no frontier is reachable from
  // the own robot; kInvalidArgument for an own index or cost matrix that does
  // not match the input.
  virtual Result<Assignment> Allocate(const AllocationInput& input) const = 0;
};

enum class CostMethod {
  kFrontierWavefronts,  // The paper's: one wavefront per frontier, stopped at the robot.
  kRobotWavefronts,     // One wavefront per robot (same ranks, cheaper when m >> n).
};

struct GreedyUtilityOptions {
  double beta = 0.1;              // Weight of the path cost against unit utility (1/m).
  double visibility_range = 5.0;  // Frontiers closer than this to an assigned one lose utility (m).
};

struct AllocatorOptions {
  CostMethod minpos_costs = CostMethod::kFrontierWavefronts;  // How MinPos fills C.
  GreedyUtilityOptions greedy;                                // Burgard et al. 2005.
};

// "minpos", "nearest", "greedy" or "hungarian" (the optimal-assignment
// baseline, hungarian_allocator.h); kInvalidArgument naming them otherwise.
Result<std::unique_ptr<FrontierAllocator>> CreateAllocator(std::string_view name,
                                                           const AllocatorOptions& options = {});

// Shared by the strategies: checks `own` and `input.costs` against the input.
Status ValidateAllocationInput(const AllocationInput& input);

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_ALLOCATOR_H_
