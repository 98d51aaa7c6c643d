// Nearest frontier (Yamauchi 1998, "Frontier-based exploration using multiple
// robots", the paper's ref. [18]): every robot heads for the frontier with the
// shortest path from itself, ignoring the others; ties to the lowest index.
// One wavefront from the robot.
#ifndef CARTOMATIC_ROBOT_EXPLORATION_NEAREST_FRONTIER_ALLOCATOR_H_
#define CARTOMATIC_ROBOT_EXPLORATION_NEAREST_FRONTIER_ALLOCATOR_H_

#include "robot/exploration/allocator.h"

namespace cartomatic::exploration {

// The frontier with the lowest finite C_own,j; kNotFound if none.
// REQUIRES: c.frontiers() == frontiers.size(); row `own` exact.
Result<Assignment> AssignNearestFrontier(const CostMatrix& c, int own,
                                         std::span<const Frontier> frontiers);

class NearestFrontierAllocator final : public FrontierAllocator {
 public:
  std::string_view name() const override { return "nearest"; }
  Result<Assignment> Allocate(const AllocationInput& input) const override;
};

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_NEAREST_FRONTIER_ALLOCATOR_H_
