#include "robot/exploration/allocator.h"

#include <string>

#include "robot/exploration/greedy_utility_allocator.h"
#include "robot/exploration/hungarian_allocator.h"
#include "robot/exploration/minpos_allocator.h"
#include "robot/exploration/nearest_frontier_allocator.h"

namespace cartomatic::exploration {

Result<std::unique_ptr<FrontierAllocator>> CreateAllocator(std::string_view name,
                                                           const AllocatorOptions& options) {
  std::unique_ptr<FrontierAllocator> allocator;
  if (name == "minpos") {
    allocator = std::make_unique<MinPosAllocator>(options.minpos_costs);
  } else if (name == "nearest") {
    allocator = std::make_unique<NearestFrontierAllocator>();
  } else if (name == "greedy") {
    allocator = std::make_unique<GreedyUtilityAllocator>(options.greedy);
  } else if (name == "hungarian") {
    allocator = std::make_unique<HungarianAllocator>();
  } else {
    return InvalidArgumentError("unknown allocation strategy '" + std::string(name) +
                                "' (expected minpos, nearest, greedy or hungarian)");
  }
  return allocator;
}

Status ValidateAllocationInput(const AllocationInput& input) {
  const int n = static_cast<int>(input.robot_cells.size());
  if (input.own < 0 || input.own >= n) {
    return InvalidArgumentError("own robot index " + std::to_string(input.own) + " outside 0.." +
                                std::to_string(n - 1));
  }
  if (input.costs != nullptr &&
      (input.costs->robots() != n ||
       input.costs->frontiers() != static_cast<int>(input.frontiers.size()))) {
    return InvalidArgumentError("cost matrix is " + std::to_string(input.costs->robots()) + " x " +
                                std::to_string(input.costs->frontiers()) + ", input has " +
                                std::to_string(n) + " robots and " +
                                std::to_string(input.frontiers.size()) + " frontiers");
  }
  return Status::Ok();
}

}  // namespace cartomatic::exploration
