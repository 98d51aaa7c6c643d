#include "robot/exploration/minpos_allocator.h"

#include <string>

namespace cartomatic::exploration {

Result<Assignment> AssignMinPos(const CostMatrix& c, int own, std::span<const Frontier> frontiers) {
  CARTO_CHECK(c.frontiers() == static_cast<int>(frontiers.size()));
  // Paper Algorithm 1: j = argmin RK_ij, "if several RK_ij are minimum then
  // choose the one with lowest cost C_ij"; then the lowest index.
  Assignment best;
  for (int j = 0; j < c.frontiers(); ++j) {
    const float cost = c.at(own, j);
    if (cost == CostMatrix::kInfinity) continue;
    const int rank = Rank(c, own, j);
    if (best.frontier < 0 || rank < best.rank || (rank == best.rank && cost < best.cost)) {
      best = Assignment{j, frontiers[j].target, cost, rank};
    }
  }
  if (best.frontier < 0) {
    return NotFoundError("no frontier reachable by robot " + std::to_string(own) + " among " +
                         std::to_string(frontiers.size()));
  }
  return best;
}

Result<Assignment> MinPosAllocator::Allocate(const AllocationInput& input) const {
  CARTO_RETURN_IF_ERROR(ValidateAllocationInput(input));
  if (input.costs != nullptr) return AssignMinPos(*input.costs, input.own, input.frontiers);
  const CostMatrix c =
      method_ == CostMethod::kFrontierWavefronts
          ? CostsFromFrontierWavefronts(input.passable, input.robot_cells, input.own,
                                        input.frontiers)
          : CostsFromRobotWavefronts(input.passable, input.robot_cells, input.frontiers);
  return AssignMinPos(c, input.own, input.frontiers);
}

}  // namespace cartomatic::exploration
