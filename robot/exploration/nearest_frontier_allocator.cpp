#include "robot/exploration/nearest_frontier_allocator.h"

#include <string>

namespace cartomatic::exploration {

Result<Assignment> AssignNearestFrontier(const CostMatrix& c, int own,
                                         std::span<const Frontier> frontiers) {
  CARTO_CHECK(c.frontiers() == static_cast<int>(frontiers.size()));
  Assignment best;
  for (int j = 0; j < c.frontiers(); ++j) {
    const float cost = c.at(own, j);
    if (cost == CostMatrix::kInfinity) continue;
    if (best.frontier < 0 || cost < best.cost) best = Assignment{j, frontiers[j].target, cost, 0};
  }
  if (best.frontier < 0) {
    return NotFoundError("no frontier reachable by robot " + std::to_string(own) + " among " +
                         std::to_string(frontiers.size()));
  }
  best.rank = Rank(c, own, best.frontier);
  return best;
}

Result<Assignment> NearestFrontierAllocator::Allocate(const AllocationInput& input) const {
  CARTO_RETURN_IF_ERROR(ValidateAllocationInput(input));
  if (input.costs != nullptr) {
    return AssignNearestFrontier(*input.costs, input.own, input.frontiers);
  }
  // Only the own robot's row is needed: one wavefront. Rank is then 0.
  const CostMatrix c = CostsFromRobotWavefronts(
      input.passable, input.robot_cells.subspan(input.own, 1), input.frontiers);
  return AssignNearestFrontier(c, 0, input.frontiers);
}

}  // namespace cartomatic::exploration
